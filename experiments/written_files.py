"""The write-or-check step of the experiment-file generators (generate_matched.py,
multiverse/generate.py): write every file, or with --check report each committed file that
differs from what the generator writes and return 1."""
import sys


def write_or_check(files, root, writer):
    """`files` maps a Path to its text; `writer` names the generator in messages."""
    check = "--check" in sys.argv[1:]
    bad = 0
    for path, text in files.items():
        if check:
            if not path.exists() or path.read_text() != text:
                print(f"{path.relative_to(root)} is not what {writer} writes", file=sys.stderr)
                bad += 1
        else:
            path.write_text(text)
    return 1 if bad else 0
