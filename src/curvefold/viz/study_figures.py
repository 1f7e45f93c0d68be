"""The figures of a rotation study, by the names they have always been imported under.

Fig. 2E and the energy diagnostics live in :mod:`curvefold.viz.energy_figures`, the tracked point's
trace (Figs. 3A, 3B) in :mod:`curvefold.viz.trace_figures`, the shared conventions (branch colours, input
records) in :mod:`curvefold.viz.study_style`.
"""

from curvefold.viz.energy_figures import (
    plot_branch_catalogue,
    plot_energy_split,
    plot_energy_vs_rotation,
    plot_moment,
)
from curvefold.viz.study_style import BRANCH_COLORS, branch_colors
from curvefold.viz.trace_figures import plot_branches_3d, plot_handle_trace

__all__ = [
    "BRANCH_COLORS",
    "branch_colors",
    "plot_branch_catalogue",
    "plot_branches_3d",
    "plot_energy_split",
    "plot_energy_vs_rotation",
    "plot_handle_trace",
    "plot_moment",
]
