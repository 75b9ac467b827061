#!/usr/bin/env python3
"""Flash, RAM and stack of every demonstration image of a bare-metal build (vse-demo-*, the
double lane change; vse-car-demo-*, the RAV4 on its compiled profile), and the figures the QEMU
runs printed (instructions per step and per loop iteration).

  size_report.py BUILD_DIR/firmware/app/boards/mps2 --machine mps2-an386 [--budget budget.txt]
                 [--markdown OUT.md] [--write-budget budget.txt]

Flash is what the estimator with its firmware loop and the board support take: .text, .rodata,
.ARM.exidx, .init_array and the .data image, less the recording the demonstration carries (the
frames and the truth, vse::demo::k*). RAM is .data + .bss + the stack's high-water mark (the
painted stack, as the run measured it). With --budget, exits 1 if an image exceeds its line of
the budget file ("MACHINE IMAGE FLASH_MAX RAM_MAX", bytes).
"""
import argparse
import glob
import os
import re
import subprocess
import sys

MARGIN = 0.10  # the budget is the measured value plus 10 %, rounded up to 256 bytes


def sections(elf):
    out = subprocess.run(["arm-none-eabi-size", "-A", elf], capture_output=True, text=True,
                         check=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def recording_bytes(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-S", "-C", elf], capture_output=True, text=True,
                         check=True).stdout
    total = 0
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[3].startswith("vse::demo::k"):
            total += int(parts[1], 16)
    return total


def run_figures(txt):
    if not os.path.exists(txt):
        return {}
    return dict(re.findall(r"(\w+)=(\S+)", open(txt).read()))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--machine", required=True)
    ap.add_argument("--budget")
    ap.add_argument("--markdown")
    ap.add_argument("--write-budget")
    args = ap.parse_args()
    rows = []
    for elf in sorted(glob.glob(os.path.join(args.dir, "vse-*demo-*.elf"))):
        image = os.path.basename(elf)[:-4]
        s = sections(elf)
        flash = sum(s.get(k, 0) for k in (".text", ".rodata", ".ARM.exidx", ".init_array",
                                            ".data")) - recording_bytes(elf)
        fig = run_figures(os.path.join(args.dir, image + ".txt"))
        stack = int(fig.get("stack_used_bytes", 0))
        ram = s.get(".data", 0) + s.get(".bss", 0) + stack
        rows.append((image, flash, s.get(".data", 0), s.get(".bss", 0), stack, ram,
                     fig.get("instructions_per_step", "?"),
                     fig.get("instructions_per_loop_iteration", "?"), "stack_used_bytes" in fig))
    if not rows:
        print("size_report: no images", file=sys.stderr)
        return 1
    print(f"{'image':40} {'flash':>7} {'data':>6} {'bss':>6} {'stack':>6} {'RAM':>7} "
          f"{'insn/step':>10} {'insn/iteration':>15}")
    for r in rows:
        print(f"{r[0]:40} {r[1]:7} {r[2]:6} {r[3]:6} {r[4]:6} {r[5]:7} {r[6]:>10} {r[7]:>15}")
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(f"| image ({args.machine}) | flash (B) | .data (B) | .bss (B) | stack (B) | "
                    "RAM (B) | instructions / step | instructions / loop iteration |\n"
                    "|---|---|---|---|---|---|---|---|\n")
            for r in rows:
                name = r[0].removeprefix("vse-").replace("demo-", "", 1)  # car-MLP-RAEKF-...
                f.write(f"| {name} | {r[1]} | {r[2]} | {r[3]} | {r[4]} | "
                        f"{r[5]} | {r[6]} | {r[7]} |\n")
    if args.write_budget:
        with open(args.write_budget, "a") as f:
            for r in rows:
                up = lambda v: int(-(-v * (1 + MARGIN) // 256) * 256)  # noqa: E731
                f.write(f"{args.machine} {r[0]} {up(r[1])} {up(r[5])}\n")
    if args.budget:
        budget = {}
        for line in open(args.budget):
            parts = line.split()
            if len(parts) == 4 and not line.startswith("#") and parts[0] == args.machine:
                budget[parts[1]] = (int(parts[2]), int(parts[3]))
        failures = 0
        for r in rows:
            if r[0] not in budget:
                print(f"FAIL {r[0]}: no budget line")
                failures += 1
                continue
            if not r[8]:
                print(f"FAIL {r[0]}: no run output (stack not measured)")
                failures += 1
            flash_max, ram_max = budget[r[0]]
            for what, value, limit in (("flash", r[1], flash_max), ("RAM", r[5], ram_max)):
                ok = value <= limit
                failures += not ok
                print(f"{'ok  ' if ok else 'FAIL'} {r[0]} {what} {value} <= {limit}")
        return 1 if failures else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
