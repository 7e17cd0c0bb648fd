#!/usr/bin/env python3
"""plot.py: the command; its code is tools/rtdtools/demo_plot.py (`plot.py --help`)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rtdtools.demo_plot import main  # noqa: E402

sys.exit(main())
