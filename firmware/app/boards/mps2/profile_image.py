#!/usr/bin/env python3
"""Where a demonstration image's instructions go: runs it under qemu-system-arm with a trace of
every translated block executed, and counts the instructions of each function, each block of a
library helper (soft-float __aeabi_* and __adddf3, libm's sinf, memset, an Eigen function the
compiler did not inline) counted to the call site. Every instruction is then given to a part of
the firmware by the source file it came from, through the debug information's inlining chain
(addr2line -i): the compiler inlines the firmware loop, the offset learning and the CAN
controller into the demonstration's main, and a function's symbol alone would count them as the
demonstration's. The parts are per estimator step.

  profile_image.py IMAGE.elf --machine mps2-an386 [--trace FILE] [--top N] [--steps N]
                   [--check-step TOL]

The counts are of the whole run (start-up and the closing report included, listed apart as
"demonstration"), divided by the steps the run printed (a board's own image: --steps, or the
whole run). QEMU counts a block's instructions when
it translates it (-d in_asm) and each execution of it (-d exec,nochain); a block left early by
an exception would be over-counted, and the demonstration raises none. With --check-step, exits
1 unless the estimator step's part is within a relative TOL of the run's own timer figure for
the step (the instruction_profile test: the attribution is right where it can be checked).
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

HELPER = re.compile(
    r"^(__aeabi_\w+|__\w*(df|sf|di|si)\d?\w*|__ieee754_\w+|__kernel_\w+|"
    r"(sin|cos|tan|atan|atan2|sqrt|exp|log|fabs|floor|ceil|rint|nearbyint|lrint|lround)f?|"
    r"mem(set|cpy|move|cmp)|_ZNK?5Eigen\S*)$")

# The firmware's parts, by the source file an instruction came from: the innermost frame of its
# inlining chain that one of these names (the first that matches). Library code (the CAN codec,
# E2E and CRC, a CanFrame's accessors, Eigen, the C++ library) counts to the part that inlined
# it, and to its own part only out of line, by its symbol; so does code without debug
# information. The estimator's files count only inside the estimator's own functions: an
# accessor inlined into the loop is the loop's work, as the run's timer counts it.
LIBRARY = None
STEP = "estimator step"
HAL = "HAL (the demonstration's CAN controller and clock)"
OTHER = "demonstration (recording, timer, receiver, start-up, report)"
FILE_PARTS = [
    (STEP, ("/firmware/include/vse/estimator/", "/model/include/")),
    ("input decoder", ("/vse/app/input_decoder.hpp",)),
    ("output encoder", ("/vse/app/output_encoder.hpp",)),
    ("sensor offsets", ("/vse/app/sensor_offsets.hpp",)),
    ("firmware loop", ("/firmware/include/vse/app/",)),
    (LIBRARY, ("/firmware/include/vse/can/", "/generated/vse/protocol/",
               "/hal/include/vse/hal/can_frame.hpp")),
    (HAL, ("/hal/",)),
    (OTHER, ("/firmware/app/boards/",)),
]
SYMBOL_PARTS = [
    (STEP, ("vse::estimator::",)),
    ("input decoder", ("vse::app::InputDecoder",)),
    ("output encoder", ("vse::app::OutputEncoder",)),
    ("sensor offsets", ("vse::app::SensorOffsetEstimator",)),
    ("firmware loop", ("vse::app::",)),
    ("CAN codec and E2E", ("vse::can::",)),
    (HAL, ("vse::hal::",)),
]


def symbol_part(name):
    # A function template's name starts with its return type ("void vse::estimator::...").
    qualified = re.sub(r"^[\w:]+ (?=vse::)", "", name)
    for part, prefixes in SYMBOL_PARTS:
        if qualified.startswith(prefixes):
            return part
    return OTHER


def file_part(chain, symbol):
    """The part of an instruction whose inlining chain (files, innermost first) is `chain`,
    inside the function `symbol` (demangled)."""
    in_estimator = symbol_part(symbol) == STEP
    for path in chain:
        for part, markers in FILE_PARTS:
            if any(m in path for m in markers):
                if part == STEP and not in_estimator:
                    break
                if part is not LIBRARY:
                    return part
                break
    return symbol_part(symbol)


def inlining_chains(image, addresses):
    """addr2line -i: for each address, the source files of its inlining chain, innermost first."""
    out = subprocess.run(["arm-none-eabi-addr2line", "-i", "-a", "-e", image],
                         input="\n".join(hex(a) for a in addresses), capture_output=True,
                         text=True, check=True).stdout.splitlines()
    chains = {}
    current = None
    for line in out:
        if line.startswith("0x"):
            current = chains.setdefault(int(line, 16), [])
        elif current is not None:
            current.append(line.rsplit(":", 1)[0])
    return chains


def demangle(names):
    out = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True,
                         check=True).stdout.splitlines()
    return dict(zip(names, out))


def run(image, machine, trace):
    cmd = ["qemu-system-arm", "-machine", machine, "-nographic", "-monitor", "none", "-serial",
           "none", "-semihosting-config", "enable=on,target=native", "-icount", "shift=0",
           "-d", "exec,nochain,in_asm", "-D", trace, "-kernel", image]
    # Semihosting writes the demonstration's lines to QEMU's standard error.
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    return done.stdout + done.stderr


def count(trace):
    """Instructions per address: its own executions, and apart the helpers' instructions called
    from there; with each address's function."""
    # A block is known by its whole key (pc, flags, cflags): under -icount QEMU translates a
    # block again, shorter, where an instruction budget runs out inside it. Each translation
    # (IN:, its instructions) is executed at once, so the next Trace line names its key.
    block = {}  # key -> the addresses of its instructions
    executed = collections.Counter()  # key -> executions, for the blocks of functions
    called = collections.Counter()  # the calling block's key -> helper instructions
    symbol = {}  # key -> the function's raw name
    translated = None
    caller = None
    trace_line = re.compile(r"\[(\w+/(\w+)/[^\]]*)\] ?(\S*)")
    with open(trace, errors="replace") as f:
        for line in f:
            c = line[0]
            if c == "0":  # an instruction of the block being translated: "0x0000a4fc:  ..."
                translated.append(int(line.split(":", 1)[0], 16))
            elif c == "I":  # "IN: symbol": a new translation
                translated = []
            elif c == "T":  # "Trace N: host [cs_base/pc/flags/cflags] symbol"
                m = trace_line.search(line)
                if not m:
                    continue
                key = m.group(1)
                if translated is not None:
                    block[key] = translated
                    translated = None
                name = m.group(3) or hex(int(m.group(2), 16))
                if HELPER.match(name):
                    called[caller] += len(block.get(key, ()))
                else:
                    executed[key] += 1
                    symbol[key] = name
                    caller = key
    own_at, helpers_at, symbol_at = collections.Counter(), collections.Counter(), {}
    for key, n in executed.items():
        for address in block[key]:
            own_at[address] += n
            symbol_at[address] = symbol[key]
    for key, n in called.items():
        if key is None:
            continue
        call_site = block[key][-1]
        helpers_at[call_site] += n
        symbol_at[call_site] = symbol[key]
    return own_at, helpers_at, symbol_at


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("image")
    ap.add_argument("--machine", required=True)
    ap.add_argument("--trace", help="keep QEMU's trace in FILE (default: a temporary file)")
    ap.add_argument("--top", type=int, default=12, help="functions listed (default 12)")
    ap.add_argument("--steps", type=int,
                    help="divide by N steps (default: the run's steps= line, else 1: the run)")
    ap.add_argument("--check-step", type=float, metavar="TOL",
                    help="fail unless the step's part is within TOL (relative) of the timer's")
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        trace = args.trace or os.path.join(tmp, "qemu.trace")
        output = run(args.image, args.machine, trace)
        own_at, helpers_at, symbol_at = count(trace)
    if "demo:" in output and "demo: ok" not in output:
        print(output + "profile_image.py: the demonstration failed", file=sys.stderr)
        return 1
    m = re.search(r"^steps=(\d+)", output, re.M)
    steps = args.steps or (int(m.group(1)) if m else 1)
    names = demangle(sorted(set(symbol_at.values())))
    chains = inlining_chains(args.image, sorted(symbol_at))
    parts = collections.defaultdict(lambda: [0, 0])
    functions = collections.Counter()
    for column, counts in ((0, own_at), (1, helpers_at)):
        for address, n in counts.items():
            name = names[symbol_at[address]]
            parts[file_part(chains.get(address, []), name)][column] += n
            functions[name] += n
    total = sum(own_at.values()) + sum(helpers_at.values())
    timer = re.search(r"instructions_per_step=(\d+) instructions_per_loop_iteration=(\d+)", output)
    print(f"{os.path.basename(args.image)}: {total} instructions in {steps} steps, "
          f"{total / steps:.0f} a step (the run's own timer: "
          f"{timer.group(1) if timer else '?'} in the estimator's step, "
          f"{timer.group(2) if timer else '?'} a loop iteration)")
    print(f"{'part':<62} {'a step':>8} {'of it, helpers':>15}")
    for part, (mine, theirs) in sorted(parts.items(), key=lambda kv: -sum(kv[1])):
        print(f"{part:<62} {(mine + theirs) / steps:8.0f} {theirs / steps:15.0f}")
    print("functions (own and helpers' instructions, a step):")
    for name, n in functions.most_common(args.top):
        print(f"  {n / steps:8.0f}  {name[:110]}")
    if args.check_step is not None:
        profiled = sum(parts[STEP]) / steps
        timed = int(timer.group(1)) if timer else 0
        rel = abs(profiled - timed) / timed if timed else float("inf")
        print(f"estimator step: profiled {profiled:.0f}, timed {timed}, relative difference "
              f"{rel:.2e} (tolerance {args.check_step:g})")
        return 0 if rel <= args.check_step else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
