"""examples/shading.ipynb, run as a notebook runs it: every code cell in order, in one
namespace, with matplotlib's non-interactive backend. The cells' asserts are the checks; the
figures are saved under target/test-output/ to be looked at."""

import json
import os
import pathlib

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "examples" / "shading.ipynb"


def test_the_example_notebook_runs_and_draws_its_figures():
    notebook = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    namespace = {"__name__": "__main__"}
    plt.close("all")
    kept = []
    # plt.show() draws nothing under Agg; keep each cell's figures before the next cell.
    original_show = plt.show
    plt.show = lambda *a, **k: kept.extend(plt.figure(n) for n in plt.get_fignums() if plt.figure(n) not in kept)
    try:
        for index, cell in enumerate(notebook["cells"]):
            if cell["cell_type"] != "code":
                continue
            source = "".join(cell["source"])
            exec(compile(source, f"{NOTEBOOK.name}, cell {index}", "exec"), namespace)
    finally:
        plt.show = original_show
    assert len(kept) == 2, f"{len(kept)} figures: the notebook draws two"
    out = pathlib.Path(os.environ.get("VKSHADE_TEST_OUTPUT", ROOT / "target" / "test-output"))
    out.mkdir(parents=True, exist_ok=True)
    for number, figure in enumerate(kept, 1):
        figure.savefig(out / f"notebook-figure-{number}.png", dpi=80)
