"""Layer 8, presentation: the notebooks' run mode, progress on the terminal, the course as a web
app; drawing (:mod:`sagedu.presentation.plots`) and the notebook apps
(:mod:`sagedu.presentation.widgets`) are loaded on first use (matplotlib, ipywidgets).
"""

from sagedu.presentation._app import (
    add_app_command,
    app_url,
    find_notebook,
    notebooks_dir,
    run_app,
    voila_command,
)
from sagedu.presentation._nbutil import (
    CancellationStudy,
    cancellation_study,
    ci_mode,
    naive_irvine,
    sweep_points,
)
from sagedu.presentation._progress import (
    Progress,
)
from sagedu.presentation._stability_plots import (
    STABILITY_STYLES,
    plot_descent,
    shade_stable_regions,
    stability_handles,
    stability_style,
    style_by_stability,
)

__all__ = [
    "notebooks_dir",
    "find_notebook",
    "voila_command",
    "app_url",
    "run_app",
    "add_app_command",
    "ci_mode",
    "sweep_points",
    "naive_irvine",
    "CancellationStudy",
    "cancellation_study",
    "Progress",
    "STABILITY_STYLES",
    "plot_descent",
    "stability_style",
    "style_by_stability",
    "stability_handles",
    "shade_stable_regions",
]


def __getattr__(name: str):
    # plots, widgets need optional libraries: imported on first attribute access
    if name in ('plots', 'widgets'):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
