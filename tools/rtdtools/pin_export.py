"""pin-export.py - Pinocchio's model of a URDF file, as plain text.

Part of `make bench-compare` (tools/bench-compare/bench-compare.cpp). Pinocchio's URDF reader
(urdfdom) is a compiled library; the benchmark builds Pinocchio header-only with its own flags
(-O3 -march=native), so it cannot link the wheel's library (a different Eigen alignment ABI).
Instead this script, run in the pin wheel's venv, reads the file with Pinocchio's own reader
(pin.buildModelFromUrdf, then pin.buildReducedModel for the locks, as tools/rtd-compare does) and
writes every number of the resulting model: per joint its name, parent, type, axis, placement
and body inertia, and every frame. bench-compare.cpp rebuilds the same pinocchio::Model from it
with Model::addJoint / appendBodyToJoint / addFrame. Floats are written with repr (round trip
exact), so the C++ model is bit for bit the one Pinocchio's reader made.

Format, one record a line, tokens separated by blanks:
  pinmodel 1 NJOINTS NFRAMES
  J NAME PARENT TYPE AX AY AZ R00 R01 .. R22 PX PY PZ MASS LX LY LZ I00 I01 I02 I11 I12 I22
  F NAME PARENT_JOINT R00 .. R22 PX PY PZ
TYPE: R (revolute, nq 1), RUB (continuous: nq 2, cos sin), P (prismatic); the axis in joint frame.
"""
import argparse
import sys

from rtdtools import compare
from rtdtools.cli import Parser



def axis_of(j):
    short = j.shortname()
    for prefix, kind in (("JointModelRUB", "RUB"), ("JointModelR", "R"), ("JointModelP", "P")):
        if short.startswith(prefix):
            tail = short[len(prefix):]
            if tail in ("X", "Y", "Z"):
                return kind, [1.0 if tail == c else 0.0 for c in "XYZ"]
            if tail in ("evoluteUnaligned", "rismaticUnaligned", "evoluteUnboundedUnaligned"):
                if tail == "evoluteUnboundedUnaligned":
                    kind = "RUB"
                return kind, [float(x) for x in j.extract().axis]
    raise SystemExit(f"pin-export: joint type {short} not supported")




def main():
    ap = Parser(prog="pin-export.py", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog="exit status: 0 the model written; 1 a file or joint type Pinocchio cannot read; 2 a\n"
                       "command-line error, or numpy and pinocchio missing (run it with build/venv-pin/bin/python).")
    ap.add_argument("urdf", metavar="URDF", help="the robot file")
    ap.add_argument("out", metavar="OUT", help="the text file to write")
    ap.add_argument("--lock", default="", metavar="J[=V],...",
                    help="joints fixed at V (rad or m, default 0) by pin.buildReducedModel, as rtd-compare does")
    a = ap.parse_args()
    try:  # here, not at the top: --help and a usage error need neither
        import numpy as np
        import pinocchio as pin
    except ImportError as e:
        print(f"pin-export.py: needs numpy and Pinocchio ({e}): run it with build/venv-pin/bin/python "
              "(make build/venv-pin/.installed makes that venv; make bench-compare does both)", file=sys.stderr)
        return 2
    model = compare.reduced_model(pin, a.urdf, compare.lock_items(a.lock))  # as rtd-compare builds it
    # The joint frames as rtdyn loads them by default (rtd/urdf.h, RTD_URDF_EXACT_FRAMES): a
    # rotation within 1e-9 of a signed permutation is that permutation, so both libraries run
    # the same robot (UR5 writes pi/2 as 1.57079632679). Pinocchio's cost does not depend on it.
    for jid in range(1, model.njoints):
        R = np.asarray(model.jointPlacements[jid].rotation)
        S = np.round(R)
        if np.all(np.abs(R - S) <= 1e-9) and np.all(np.abs(S).sum(axis=0) == 1) and np.linalg.det(S) > 0:
            M = model.jointPlacements[jid]
            model.jointPlacements[jid] = pin.SE3(S, M.translation)
    f = lambda x: repr(float(x))
    lines = [f"pinmodel 1 {model.njoints - 1} {len(model.frames)}"]
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        kind, ax = axis_of(j)
        M = model.jointPlacements[jid]
        I = model.inertias[jid]
        In = np.asarray(I.inertia)
        lines.append(" ".join(["J", model.names[jid], str(model.parents[jid]), kind] + [f(x) for x in ax]
                              + [f(x) for x in np.asarray(M.rotation).ravel()] + [f(x) for x in M.translation]
                              + [f(I.mass)] + [f(x) for x in I.lever]
                              + [f(In[0, 0]), f(In[0, 1]), f(In[0, 2]), f(In[1, 1]), f(In[1, 2]), f(In[2, 2])]))
    for fr in model.frames:
        lines.append(" ".join(["F", fr.name, str(fr.parentJoint)]
                              + [f(x) for x in np.asarray(fr.placement.rotation).ravel()]
                              + [f(x) for x in fr.placement.translation]))
    with open(a.out, "w") as out:
        out.write("\n".join(lines) + "\n")
