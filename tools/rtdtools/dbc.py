"""rtd-dbc - the DBC file of one CAN bus speaking the MIT actuator protocol (make dbc).

The protocol is read from the codec's own header: the field layouts (RTD_MIT_CMD_LAYOUT,
RTD_MIT_REPLY_LAYOUT) and the drive models' ranges (RTD_MIT_MODELS), so the DBC and the C codec
come from one description. Each joint (drive) on the bus gives
  - a command message cmd_<id> (8 bytes, id = the drive's CAN id): p_des v_des kp kd t_ff;
  - its signals in the reply message reply_<reply id>, multiplexed by the drive-id byte:
    p_<n> v_<n> t_<n> (and temperature_degc_<n> error_code_<n> in 8-byte replies).
All signals are big-endian (DBC @0), unsigned, factor (hi - lo) / (2^bits - 1), offset lo: the
firmware's uint_to_float. Encoding through a DBC rounds where the firmware truncates (rtd/mit.h
states the project's rule): the two differ by at most one LSB.

Drive-side values: the joint-side mapping (sign, zero offset) is configuration of the controller,
not of the wire, and is not in the DBC.
"""
# Importable (tools/check-dbc-log loads it): load_protocol(), parse_joint(), make_dbc().
import argparse
import re
import sys

from rtdtools.cli import Parser

ERROR_CODES = ["none", "over-temperature", "over-current", "over-voltage", "under-voltage", "encoder",
               "phase-current unbalance"]
UNITS = {"p_des": "rad", "v_des": "rad/s", "kp": "N m/rad", "kd": "N m s/rad", "t_ff": "N m",
         "p": "rad", "v": "rad/s", "t": "N m", "temperature_degc": "degC", "error_code": ""}


def _macro(text, name):
    m = re.search(r"#define\s+" + name + r"\(X\)((?:[^\n]*\\\n)*[^\n]*)", text)
    if not m:
        raise SystemExit(f"rtd-dbc: {name} not found in the header")
    return m.group(1)


def load_protocol(header="include/rtd/mit.h"):
    """{'cmd': [(field, name, msb_offset, bits)], 'reply': [...], 'models': {NAME: {...}}}"""
    with open(header) as f:
        text = f.read()
    lay = r"X\(\s*(\w+)\s*,\s*(\w+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)"
    proto = {}
    for key, macro in (("cmd", "RTD_MIT_CMD_LAYOUT"), ("reply", "RTD_MIT_REPLY_LAYOUT")):
        proto[key] = [(a, b, int(c), int(d)) for a, b, c, d in re.findall(lay, _macro(text, macro))]
        if not proto[key]:
            raise SystemExit(f"rtd-dbc: {header}: {macro} has no fields")
    num = r"\s*([0-9.]+)\s*"
    models = {}
    for m in re.findall(r"X\(\s*(\w+)\s*," + ",".join([num] * 5) + r"\)", _macro(text, "RTD_MIT_MODELS")):
        p, v, t, kp, kd = (float(x) for x in m[1:])
        models[m[0]] = {"p": (-p, p), "v": (-v, v), "t": (-t, t), "kp": (0.0, kp), "kd": (0.0, kd)}
    if not models:
        raise SystemExit(f"rtd-dbc: {header}: RTD_MIT_MODELS has no models")
    proto["models"] = models
    return proto


def dbc_start(msb_offset):
    """DBC start bit of a big-endian signal: the position of its most significant bit."""
    return (msb_offset // 8) * 8 + (7 - msb_offset % 8)


def _num(x):
    return repr(float(x)) if x != int(x) else str(int(x))


def parse_joint(spec):
    parts = spec.split(":")
    if len(parts) < 2 or len(parts) > 4:
        raise ValueError(f"joint '{spec}': expected CAN_ID:MODEL[:REPLY_ID[:REPLY_LEN]]")
    can_id = int(parts[0], 0)
    reply_id = int(parts[2], 0) if len(parts) > 2 else 0
    reply_len = int(parts[3]) if len(parts) > 3 else 8
    if not 1 <= can_id <= 0x7FF or not 0 <= reply_id <= 0x7FF or reply_len not in (6, 8):
        raise ValueError(f"joint '{spec}': id 1..0x7FF, reply id 0..0x7FF, reply length 6 or 8")
    return {"can_id": can_id, "model": parts[1], "reply_id": reply_id, "reply_len": reply_len}


def make_dbc(proto, joints):
    """The DBC text of one bus with these joints (dicts as parse_joint returns)."""
    models = proto["models"]
    ids = set()
    for j in joints:
        if j["model"] not in models:
            raise ValueError(f"joint {j['can_id']}: unknown model '{j['model']}' (known: {', '.join(models)})")
        if j["can_id"] in ids:
            raise ValueError(f"joint {j['can_id']}: CAN id used twice")
        ids.add(j["can_id"])
    replies = {}
    for j in joints:
        replies.setdefault(j["reply_id"], []).append(j)
    for rid, js in replies.items():
        if rid in ids:
            raise ValueError(f"reply id {rid:#x} is also a drive's command id")
        if len({j["reply_len"] for j in js}) != 1:
            raise ValueError(f"reply id {rid:#x}: drives with different reply lengths cannot share one DBC message")
        if len({j["can_id"] & 0xFF for j in js}) != len(js):
            raise ValueError(f"reply id {rid:#x}: two drives with the same drive-id byte")
    drive = lambda j: f"DRIVE_{j['can_id']}"
    out = ['VERSION ""', "", "NS_ :", "", "BS_:", "",
           "BU_: HOST " + " ".join(drive(j) for j in joints), ""]
    lo_hi = lambda m, f: models[m][{"p_des": "p", "v_des": "v", "t_ff": "t"}.get(f, f)]
    comments = []
    for j in joints:
        out.append(f"BO_ {j['can_id']} cmd_{j['can_id']}: 8 HOST")
        for field, name, off, bits in proto["cmd"]:
            lo, hi = lo_hi(j["model"], name)
            factor = (hi - lo) / ((1 << bits) - 1)
            out.append(f' SG_ {name} : {dbc_start(off)}|{bits}@0+ ({factor!r},{_num(lo)}) [{_num(lo)}|{_num(hi)}] '
                       f'"{UNITS[name]}" {drive(j)}')
        out.append("")
        comments.append(f'CM_ BO_ {j["can_id"]} "MIT command to drive {j["can_id"]} ({j["model"]}); '
                        f'FF FF FF FF FF FF FF FC/FD/FE are enter/exit motor mode and set zero";')
    vals = []
    for rid, js in sorted(replies.items()):
        n = js[0]["reply_len"]
        out.append(f"BO_ {rid} reply_{rid}: {n} Vector__XXX")
        for field, name, off, bits in proto["reply"]:
            if off + bits > 8 * n:
                continue
            if name == "drive_id":
                out.append(f' SG_ drive_id M : {dbc_start(off)}|{bits}@0+ (1,0) [0|{(1 << bits) - 1}] "" HOST')
                continue
            for j in js:
                mux = j["can_id"] & 0xFF
                sig = f"{name}_{j['can_id']}"
                if name in ("temperature_degc", "error_code"):
                    factor, lo, hi = 1.0, 0.0, float((1 << bits) - 1)
                else:
                    lo, hi = models[j["model"]][name]
                    factor = (hi - lo) / ((1 << bits) - 1)
                out.append(f' SG_ {sig} m{mux} : {dbc_start(off)}|{bits}@0+ ({_num(factor) if factor == 1 else repr(factor)},'
                           f'{_num(lo)}) [{_num(lo)}|{_num(hi)}] "{UNITS[name]}" HOST')
                if name == "error_code":
                    vals.append(f"VAL_ {rid} {sig} " + " ".join(f'{i} "{t}"' for i, t in enumerate(ERROR_CODES)) + " ;")
        out.append("")
        comments.append(f'CM_ BO_ {rid} "MIT replies, multiplexed by the drive-id byte (the low byte of the drive\'s CAN id)";')
    out += comments + [""] + vals + [""]
    return "\n".join(out)




EPILOG = """\
JOINT fields: CAN_ID the drive's command id (1..0x7FF, decimal or 0x hex); MODEL a drive model of
RTD_MIT_MODELS in the header (e.g. AK80_9); REPLY_ID the id the drive answers on (0..0x7FF,
default 0); REPLY_LEN the reply's length in bytes, 6 or 8 (default 8: with temperature and error
code). Drives may share a reply id if their reply lengths agree and their CAN ids differ in the
low byte.

exit status: 0 the DBC was written; 1 a joint table the DBC cannot describe, or a header without
the layouts (the message says why); 2 a command-line error."""


def main():
    ap = Parser(prog="rtd-dbc", formatter_class=argparse.RawDescriptionHelpFormatter, description=__doc__,
                epilog=EPILOG)
    ap.add_argument("--header", default="include/rtd/mit.h", metavar="FILE",
                    help="the codec's header, read for the field layouts and the drive models (default %(default)s)")
    ap.add_argument("--joint", action="append", required=True, metavar="CAN_ID:MODEL[:REPLY_ID[:REPLY_LEN]]",
                    help="one drive on the bus (at least one; repeat the option for each drive)")
    ap.add_argument("-o", "--output", metavar="FILE", help="write the DBC here (default: standard output)")
    a = ap.parse_args()
    try:
        text = make_dbc(load_protocol(a.header), [parse_joint(s) for s in a.joint])
    except ValueError as e:
        print(f"rtd-dbc: {e}", file=sys.stderr)
        return 1
    if a.output:
        with open(a.output, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)
    return 0
