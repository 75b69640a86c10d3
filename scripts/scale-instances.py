#!/usr/bin/env python3
"""The scale test (instanced against distinct copies of the monastery: load, build, memory),
which lives beside the other peer benchmarks: runs bench/peers/scale-instances.py with these
arguments."""
import os, pathlib, sys

script = pathlib.Path(__file__).resolve().parent.parent / "bench" / "peers" / "scale-instances.py"
os.execv(sys.executable, [sys.executable, str(script), *sys.argv[1:]])
