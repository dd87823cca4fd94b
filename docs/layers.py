"""The package's layers, read from its own imports (for the Architecture page and its test).

``package_imports()`` parses every module of ``auv_control`` (without importing
it) and returns which subpackage imports which; ``draw_layers()`` draws that as
the layer picture of the Architecture page, so the picture is always the code's.
"""

import ast
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

PACKAGE = Path(__file__).resolve().parent.parent / "auv_control"

#: The layers, top first, as drawn; within a row, the left entry may import the right one.
LAYERS = (
    ("cli",),
    ("studies",),
    ("plotting",),
    ("analysis", "simulation"),
    ("controllers", "vehicles"),
    ("blocks",),
    ("_validation", "_version", "_namespace"),
)

#: One line per layer entry, shown in the picture.
ROLES = {
    "cli": "auv-control and its commands",
    "studies": "paper, Monte Carlo, REMUS,\n6-DOF, comparison, output files",
    "plotting": "figure style; response, analysis\nand Monte Carlo figures",
    "analysis": "operating points, trims, margins,\nsampled loops, chattering",
    "simulation": "simulate, the batch engines,\nthe sampled loop",
    "controllers": "control laws, SMC, ISMC and\nthe other controllers, gains",
    "vehicles": "parameters, equations of motion,\nplants, actuators",
    "blocks": "the block protocol, compose,\nthe loop rule, the tracer",
    "_validation": "argument checks",
    "_version": "__version__",
    "_namespace": "builds each __all__",
}


def _module(path):
    """Dotted parts of a module below the package root (``['studies', 'scenario']``)."""
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def package_imports():
    """``{(importer, imported): [module paths]}`` between layer entries of the package.

    A layer entry is a subpackage (``'studies'``) or a top-level private module
    (``'_validation'``); ``'auv_control'`` stands for the package's own
    ``__init__``. Imports inside one entry are left out.

    Returns
    -------
    dict
    """
    edges = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = _module(path)
        if not parts or parts == ["__main__"]:
            continue  # the package's __init__ and __main__ sit above every layer
        package = parts if path.name == "__init__.py" else parts[:-1]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom) or node.level == 0:
                continue
            base = package[: len(package) - (node.level - 1)]
            target = base + (node.module.split(".") if node.module else [])
            source_unit = parts[0]
            target_unit = target[0] if target else "auv_control"
            if target_unit != source_unit:
                key = (source_unit, target_unit)
                edges.setdefault(key, []).append(str(path.relative_to(PACKAGE)))
    return edges


#: The order imports must follow: an entry may import only entries after it.
ORDER = tuple(unit for layer in LAYERS for unit in layer)


def rank(unit):
    """Position of a layer entry in :data:`ORDER` (0 at the top)."""
    if unit not in ORDER:
        raise KeyError(f"{unit!r} is in no layer of LAYERS; add it")
    return ORDER.index(unit)


def draw_layers(ax=None):
    """Draw the layers as boxes, top to bottom, with the imports between them as arrows.

    Returns
    -------
    matplotlib.figure.Figure
    """
    edges = package_imports()
    if ax is None:
        fig, ax = plt.subplots(figsize=(10.0, 7.6), layout="constrained")
    else:
        fig = ax.figure
    width, height, gap = 3.8, 1.0, 0.5
    centres = {}
    for row, layer in enumerate(LAYERS):
        y = -row * (height + gap)
        for col, unit in enumerate(layer):
            x = (col - (len(layer) - 1) / 2) * (width + 0.5)
            centres[unit] = (x, y)
            ax.add_patch(FancyBboxPatch(
                (x - width / 2, y - height / 2), width, height,
                boxstyle="round,pad=0.02,rounding_size=0.1",
                facecolor="#E8F1FA" if not unit.startswith("_") else "#F2F2F2",
                edgecolor="#0072B2", linewidth=1.2,
            ))
            label = unit if unit.startswith("_") else f"{unit}/"
            ax.text(x, y + 0.24, label, ha="center", va="center", fontsize=11,
                    fontweight="bold", family="monospace")
            ax.text(x, y - 0.13, ROLES.get(unit, ""), ha="center", va="center", fontsize=8.5,
                    linespacing=1.1)
    for (source, target), _ in sorted(edges.items()):
        if target not in centres or target.startswith("_"):
            continue  # every layer may use the bottom utilities; __init__ imports: see the test
        (x0, y0), (x1, y1) = centres[source], centres[target]
        if abs(y0 - y1) < 1e-9:  # same row: side to side
            side = np.sign(x1 - x0) * width / 2
            ax.add_patch(FancyArrowPatch((x0 + side, y0), (x1 - side, y1), arrowstyle="-|>",
                                         mutation_scale=10, linewidth=0.8, color="#555555"))
            continue
        upward = target not in ORDER or rank(target) <= rank(source)
        ax.add_patch(FancyArrowPatch(
            (x0, y0 - height / 2), (x1, y1 + height / 2),
            arrowstyle="-|>", mutation_scale=10, linewidth=0.8, alpha=0.55,
            color="#D55E00" if upward else "#555555",
            connectionstyle="arc3,rad=0.12",
        ))
    widest = max(len(layer) for layer in LAYERS)
    half = (widest - 1) / 2 * (width + 0.5) + width / 2 + 0.2
    ax.set_xlim(-half, half)
    ax.set_ylim(-(len(LAYERS) - 1) * (height + gap) - height, height)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Layers of auv_control, top to bottom: an arrow is an import\n"
                 "(read from the code; arrows to the private bottom modules left out)",
                 fontsize=11)
    return fig
