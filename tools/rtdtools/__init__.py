"""rtdtools - the code of the project's Python tools, one module per tool.

Each command in tools/ (rtd-dbc, rtd-plot, check-callgraph, ...) is a thin wrapper that puts this
package on sys.path and calls its module's main(); tests/tools/ tests the modules with unittest.
The modules need the standard library only, but for the packages each names where it needs them
(cantools, matplotlib, numpy, Pinocchio: the git-ignored virtual environments under build/).
"""
import os

TOOLS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # tools/
ROOT = os.path.dirname(TOOLS)  # the project's top folder
