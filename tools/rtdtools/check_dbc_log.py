"""check-dbc-log - the DBC against the project's codec, on a candump -L log of a real vcan run.

A step of `make test-can` (mk/can.mk), which runs it with the Python of build/venv-can.

EXPECTED.jsonl is written by tests/vcan/test_vcan_can.c during the run: a first line with the
joint table (interface, CAN id, reply id, reply length, model) and the marker ids, then one line
per protocol frame with its bytes and what the project's codec decoded from it (for commands
also the values it was asked to encode). This tool, with cantools (run it with the venv's Python):
  1. loads the example DBC in strict mode;
  2. generates one DBC per bus from the joint table with tools/rtd-dbc and loads each strictly;
  3. reads the candump log with cantools' own log parser: every line parses, and apart from the
     marker frames the log holds exactly the run's frames, in order, byte for byte;
  4. decodes every frame through the DBC: each value equals the codec's to within 1e-6 LSB;
  5. encodes every command's (clamped) input through the DBC: each raw field is the codec's or
     one above it (the DBC rounds, the codec truncates as the firmware does), never anything else.
Writes "PASSED FAILED" (these five checks) to OUT.
"""
import argparse
import json
import sys

from rtdtools import dbc
from rtdtools.cli import Parser

CANTOOLS_MISSING = """\
{prog}: needs the Python package cantools ({why}); the project's virtual environment build/venv-can
has it (mk/can.mk pins cantools==45.1.0): `make build/venv-can/.ok` makes it, then run
build/venv-can/bin/python tools/check-dbc-log ... (`make test-can` does both)"""

EPILOG = """\
exit status: 0 all five checks passed; 1 one failed (the counts are in OUT); 2 a command-line error
or cantools missing."""




def parse_args():
    ap = Parser(prog="check-dbc-log", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("--example", required=True, metavar="FILE.dbc",
                    help="the example DBC that make dbc wrote (build/can/mit-example.dbc), loaded strictly")
    ap.add_argument("--header", default="include/rtd/mit.h", metavar="FILE",
                    help="the codec's header, for the protocol (default %(default)s)")
    ap.add_argument("--results", required=True, metavar="OUT", help='file to write "PASSED FAILED" into')
    ap.add_argument("expected", metavar="EXPECTED.jsonl", help="the run's joint table and frames (tests/vcan/test_vcan_can.c)")
    ap.add_argument("log", metavar="CANDUMP.log", help="candump -L's log of the same run")
    return ap.prog, ap.parse_args()


class Checks:
    """The five checks' verdicts: each printed as it is made, the counts written to OUT at the end."""

    def __init__(self, results_path):
        self.results_path = results_path
        self.results = []

    def check(self, name, errors):
        ok = not errors
        self.results.append(ok)
        print(f"{'ok  ' if ok else 'FAIL'}  dbc: {name}")
        for e in errors[:10]:
            print(f"        {e}")
        if len(errors) > 10:
            print(f"        ... and {len(errors) - 10} more")
        return ok

    def finish(self):
        passed = sum(self.results)
        with open(self.results_path, "w") as f:
            f.write(f"{passed} {len(self.results) - passed}\n")
        return 0 if all(self.results) and len(self.results) == 5 else 1


def example_errors(cantools, path):
    """Check 1: the example DBC loads in strict mode."""
    try:
        cantools.database.load_file(path, database_format="dbc", strict=True)
    except Exception as e:  # cantools raises several types
        return [f"{path}: {e}"]
    return []


def read_run(expected, log):
    """The run's JSON lines and the candump log's non-empty lines (OSError, ValueError when unreadable)."""
    with open(expected) as f:
        lines = [json.loads(l) for l in f if l.strip()]
    with open(log) as f:
        log_lines = [l for l in f if l.strip()]
    return lines, log_lines


def bus_dbcs(cantools, proto, head):
    """Check 2: one DBC per bus from the joint table, each loaded strictly; returns ({iface: db}, errors)."""
    errs, dbs = [], {}
    for iface in sorted({j["iface"] for j in head["joints"]}):
        js = [dbc.parse_joint(f"{j['can_id']}:{j['model']}:{j['reply_id']}:{j['reply_len']}")
              for j in head["joints"] if j["iface"] == iface]
        try:
            dbs[iface] = cantools.database.load_string(dbc.make_dbc(proto, js), database_format="dbc", strict=True)
        except Exception as e:
            errs.append(f"{iface}: {e}")
    return dbs, errs


def parse_log(cantools, path, log_lines, markers):
    """The log's protocol frames as (line number, channel, id, data), by cantools' parser; and errors."""
    errs, logged = [], []
    parser = cantools.logreader.Parser()
    for n, line in enumerate(log_lines, 1):
        entry = parser.parse(line)
        if entry is None:
            errs.append(f"{path}:{n}: not a candump -L line: {line.strip()!r}")
            continue
        if entry.frame_id in markers:
            continue
        logged.append((n, entry.channel, entry.frame_id, bytes(entry.data)))
    return logged, errs


def match_frames(path, logged, frames):
    """Check 3: the logged frames against the run's, in order on each bus; returns (matched pairs, errors)."""
    errs, pairs = [], []
    if len(logged) != len(frames):
        errs.append(f"{path}: {len(logged)} protocol frames logged, the run sent {len(frames)}")
    # candump reads the interfaces' sockets in turn: order holds per interface, not across them
    for iface in sorted({fr["iface"] for fr in frames} | {l[1] for l in logged}):
        got = [l for l in logged if l[1] == iface]
        sent = [fr for fr in frames if fr["iface"] == iface]
        if len(got) != len(sent):
            errs.append(f"{path}: {iface}: {len(got)} frames logged, the run sent {len(sent)}")
        for (n, ch, fid, data), fr in zip(got, sent):
            want = (fr["iface"], fr["id"], bytes.fromhex(fr["data"]))
            if (ch, fid, data) != want:
                errs.append(f"{path}:{n}: {ch} {fid:03X}#{data.hex().upper()}, the run sent "
                            f"{want[0]} {want[1]:03X}#{want[2].hex().upper()}")
            else:
                pairs.append(((n, ch, fid, data), fr))
    return pairs, errs


def signal_names(head, ch, fid, fr):
    """{codec field: DBC signal}: a reply's signals carry the joint's CAN id, a command's do not."""
    if fr["kind"] == "cmd":
        return {k: k for k in fr["decoded"]}
    did = fr["decoded"]["drive_id"]
    cid = [j["can_id"] for j in head["joints"] if j["iface"] == ch and j["reply_id"] == fid
           and j["can_id"] & 0xFF == did][0]
    return {k: (k if k == "drive_id" else f"{k}_{cid}") for k in fr["decoded"]}


def decode_errors(path, n, msg, data, names, fr):
    """Check 4 on one frame: each DBC-decoded value against the codec's; returns (errors, worst LSB)."""
    errs, worst = [], 0.0
    dec = msg.decode(data, decode_choices=False, allow_truncated=False)
    for k, sig_name in names.items():
        sig = msg.get_signal_by_name(sig_name)
        lsb = sig.scale if hasattr(sig, "scale") else sig.conversion.scale
        got, want = float(dec[sig_name]), float(fr["decoded"][k])
        err = abs(got - want) / lsb
        worst = max(worst, err)
        if err > 1e-6:
            errs.append(f"{path}:{n}: {sig_name}: DBC {got!r}, codec {want!r}")
    return errs, worst


def encode_errors(path, n, msg, data, fr):
    """Check 5 on one command: the DBC's raw fields for the clamped input against the codec's;
    returns (errors, fields rounded up)."""
    errs, raise_up = [], 0
    raw_codec = msg.decode(data, decode_choices=False, scaling=False)
    values = {}
    for k, v in fr["input"].items():
        sig = msg.get_signal_by_name(k)
        values[k] = min(max(v, sig.minimum), sig.maximum)  # the protocol's clamp
    raw_dbc = msg.decode(msg.encode(values, strict=True), decode_choices=False, scaling=False)
    for k in values:
        d = raw_dbc[k] - raw_codec[k]
        raise_up += d
        if d not in (0, 1):
            errs.append(f"{path}:{n}: {k}: DBC raw {raw_dbc[k]}, codec raw {raw_codec[k]} (input {values[k]!r})")
    return errs, raise_up


def codec_checks(checks, path, head, dbs, pairs):
    """Checks 4 and 5: every matched frame decoded, every command encoded, through its bus's DBC."""
    derrs, eerrs, worst = [], [], 0.0
    raise_up = 0
    for (n, ch, fid, data), fr in pairs:
        db = dbs.get(ch)
        if db is None:
            derrs.append(f"{path}:{n}: no DBC for {ch}")
            continue
        msg = db.get_message_by_frame_id(fid)
        errs, w = decode_errors(path, n, msg, data, signal_names(head, ch, fid, fr), fr)
        derrs += errs
        worst = max(worst, w)
        if fr["kind"] == "cmd":
            errs, up = encode_errors(path, n, msg, data, fr)
            eerrs += errs
            raise_up += up
    checks.check(f"the DBC decodes every frame like the codec (worst {worst:.1e} LSB)", derrs)
    checks.check(f"DBC encoding is the codec's or one LSB above ({raise_up} fields rounded up)", eerrs)


def main():
    prog, a = parse_args()
    try:
        import cantools  # here, not at the top: --help and a usage error need no cantools
    except ImportError as e:
        print(CANTOOLS_MISSING.format(prog=prog, why=e), file=sys.stderr)
        return 2
    checks = Checks(a.results)
    proto = dbc.load_protocol(a.header)
    checks.check("the example DBC loads in strict mode", example_errors(cantools, a.example))
    try:
        lines, log_lines = read_run(a.expected, a.log)
    except (OSError, ValueError) as e:
        for name in ("per-bus DBCs load strictly", "log matches the run", "DBC decodes like the codec",
                     "DBC encodes within one LSB of the codec"):
            checks.check(name, [f"no data from the vcan run: {e}"])
        return checks.finish()
    head, frames = lines[0], lines[1:]
    dbs, errs = bus_dbcs(cantools, proto, head)
    checks.check(f"per-bus DBCs ({', '.join(sorted(dbs))}) load strictly", errs)
    logged, errs = parse_log(cantools, a.log, log_lines, set(head["markers"]))
    pairs, match_errs = match_frames(a.log, logged, frames)
    checks.check(f"the log parses and holds the run's {len(frames)} frames, in order on each bus", errs + match_errs)
    codec_checks(checks, a.log, head, dbs, pairs)
    return checks.finish()
