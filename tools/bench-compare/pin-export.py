#!/usr/bin/env python3
"""pin-export.py: the command; its code is tools/rtdtools/pin_export.py (`pin-export.py --help`)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from rtdtools.pin_export import main  # noqa: E402

sys.exit(main())
