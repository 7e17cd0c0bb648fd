"""The tools' command lines: argparse, with the project's conventions (tools/test-help)."""
import argparse
import sys


class Parser(argparse.ArgumentParser):
    """argparse whose usage error is one line on stderr, exit status 2, naming an unknown option
    first (argparse itself would rather report a missing argument)."""

    def parse_known_args(self, args=None, namespace=None):
        self._argv = sys.argv[1:] if args is None else list(args)
        return super().parse_known_args(args, namespace)

    def error(self, message):
        unknown = [a for a in getattr(self, "_argv", []) if a.startswith("-") and len(a) > 1 and not a[1].isdigit()
                   and not any(o.startswith(a.split("=", 1)[0]) for o in self._option_string_actions)]
        if unknown:
            message = f"unknown option '{unknown[0]}'"
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")
