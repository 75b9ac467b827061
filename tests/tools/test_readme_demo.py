#!/usr/bin/python3
"""The README's main job prints what the README says it prints: tools/demo.sh's vse-sim and
vse-estimate commands, run with this build's tools, give the summary the README quotes, line
for line, so that a change that moves the demo's figures must update the README's copy too.

    test_readme_demo.py BUILD_DIR
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
BUILD = None


def demo_commands():
    """demo.sh's vse-sim and vse-estimate command lines, continuation lines joined."""
    with open(os.path.join(ROOT, "tools", "demo.sh")) as f:
        script = f.read().replace("\\\n", " ")
    return [line.split() for line in script.splitlines()
            if re.match(r"build/release/tools/vse-(sim|estimate) ", line)]


def readme_summary():
    """The indented block after "The demo prints what it ran and how it went:", without the
    demo script's own last line."""
    with open(os.path.join(ROOT, "README.md")) as f:
        text = f.read()
    block = text.split("The demo prints what it ran and how it went:\n\n", 1)[1]
    lines = []
    for line in block.splitlines():
        if not line.startswith("    "):
            break
        lines.append(line[4:])
    return [line for line in lines if line.startswith(("vse-estimate:", "  "))]


class ReadmeDemo(unittest.TestCase):
    def test_the_demo_prints_the_readme_summary(self):
        commands = demo_commands()
        self.assertEqual([os.path.basename(c[0]) for c in commands], ["vse-sim", "vse-estimate"])
        expected = readme_summary()
        self.assertEqual(len(expected), 5, expected)
        with tempfile.TemporaryDirectory() as out:
            summaries = []  # each command's standard error; vse-estimate's is the summary
            for command in commands:
                args = [a.replace('"$out', out).replace('"', "") for a in command[1:]]
                tool = os.path.join(BUILD, "tools", os.path.basename(command[0]))
                run = subprocess.run([tool, *args], capture_output=True, text=True, check=True)
                summaries.append(run.stderr.splitlines())
        self.assertEqual(summaries[1], expected)


if __name__ == "__main__":
    BUILD = sys.argv.pop(1)
    unittest.main(verbosity=2)
