#!/usr/bin/python3
"""Draw a configuration snapshot: spherocylinders to scale in the sheared cell.

Usage:
  draw_config.py ARCHIVE --task KEY [-o OUT.png] [--color size|contacts] [--forces] [--dpi D]
  draw_config.py CONFIG.txt [-o OUT.pdf] ...          (a sphero text configuration)
  draw_config.py RESULT.h5 [...]                        (a sphero-run result: its .final.txt)

Particles crossing the boundary are drawn with their Lees-Edwards images, clipped to the square
cell; the sheared unit cell is dashed.  --color contacts colours by touching neighbours and
--forces draws the contact-force network (line width ~ |F| = (1/d)(1 - r/d)), both computed
from the geometry.  The output format follows the file extension (png, pdf, svg).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import h5py  # noqa: E402

from sphero_analysis import archive, drawing, plotting  # noqa: E402
from sphero_analysis.config_text import read_configuration  # noqa: E402
from sphero_analysis.errors import AnalysisError  # noqa: E402


def load_configuration(path, task=None):
    """(configuration dict, label) from an archive + task key, a task result, or a text file."""
    if h5py.is_hdf5(path):
        ds = archive.load([path])
        if task is None:
            if len(ds) == 1:
                return ds.final_configuration(0), ds.key[0]
            raise AnalysisError(f"'{path}' holds {len(ds)} tasks: name one with --task KEY "
                                f"(e.g. {ds.key[0]})")
        try:
            i = ds.find(task)
        except KeyError as e:
            raise AnalysisError(str(e.args[0])) from None
        return ds.final_configuration(i), task
    return read_configuration(path), os.path.basename(path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("input", help="sweep archive, task result or text configuration")
    p.add_argument("--task", help="task key in an archive (e.g. a1_p0.85_g0.001_s1)")
    p.add_argument("-o", "--output", help="output file (default: <task or input>.png)")
    p.add_argument("--color", choices=("size", "contacts"), default="size",
                   help="colour particles by size or by touching neighbours")
    p.add_argument("--forces", action="store_true", help="draw the contact-force network")
    p.add_argument("--dpi", type=float, default=150,
                   help="PNG resolution (default 150; lower for a smaller file)")
    a = p.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        conf, label = load_configuration(a.input, a.task)
    except AnalysisError as e:
        print(f"draw_config: {e}", file=sys.stderr)
        return 1
    fig, ax, pairs = drawing.draw(conf, color_by=a.color, forces=a.forces)
    ax.set_title(f"{label}: " + ax.get_title(), fontsize=8)
    crossed = int(pairs["crossed"].sum())
    if crossed:
        print(f"draw_config: warning: {crossed} pair(s) of spines cross (unphysical); they are "
              f"drawn but get no force", file=sys.stderr)
    out = a.output or (os.path.splitext(os.path.basename(label))[0] + ".png")
    fig.tight_layout()
    fig.savefig(out, dpi=a.dpi)
    plotting.plt.close(fig)
    n = len(conf["x"])
    print(f"{out}: {n} particles, {int((~pairs['crossed']).sum())} touching pairs "
          f"(mean {2 * (~pairs['crossed']).sum() / n:.3g} per particle)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
