"""Shared helpers of the plotted examples: the output directory and the matplotlib backend."""

import argparse
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: write PNGs, never open a window

REPO_ROOT = Path(__file__).resolve().parents[2]


def output_dir(argv=None, description=""):
    """The output directory from the command line (default: <repo>/target/figures), created."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "out_dir",
        nargs="?",
        default=os.environ.get("OSC_FIGURES_DIR", str(REPO_ROOT / "target" / "figures")),
        help="directory for the PNG (default: target/figures)",
    )
    args = parser.parse_args(argv)
    path = Path(args.out_dir)
    path.mkdir(parents=True, exist_ok=True)
    return path
