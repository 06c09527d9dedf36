"""The harness the tests/check_<script>.py programs share: each is called by ctest as
`check_<script>.py SCRIPTS_DIR WORK_DIR`, writes run directories by hand under WORK_DIR (emptied
first), runs scripts/<script>.py on them and checks its answers; ctest passes it on the line
"all <name> checks passed" (PASS_REGULAR_EXPRESSION in tests/CMakeLists.txt)."""
import os, shutil, sys


class ScriptChecks:
    def __init__(self, name, argv=None):
        argv = sys.argv if argv is None else argv
        self.name, self.scripts, self.work = name, argv[1], argv[2]
        shutil.rmtree(self.work, ignore_errors=True)
        os.makedirs(self.work)
        self.failures = []

    def check(self, what, cond, detail=""):
        """record a failed check, printing what it was and the evidence"""
        if not cond:
            self.failures.append(what)
            print(f"FAILED: {what}\n{detail}")

    def finish(self):
        """exit 1 naming the count of failures, else print the line ctest looks for"""
        if self.failures:
            print(f"{len(self.failures)} {self.name} check(s) failed")
            sys.exit(1)
        print(f"all {self.name} checks passed")
