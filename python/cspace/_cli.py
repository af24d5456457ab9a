"""The `cspace` command, installed with the package: the same command line as the binary
(`cargo install` or `cargo build`), run by the package's compiled extension."""
import sys

from ._cspace import _run_cli


def main():
    sys.exit(_run_cli(["cspace", *sys.argv[1:]]))
