"""Sliders that redraw the start-up (workbook chapter 6): gear ratio, mass, gradient, throttle.

>>> explorer = StartupExplorer("paper")
>>> print(explorer.update(i_g=3.0).status)
ok
>>> explorer.summary()  # doctest: +ELLIPSIS
'final speed 30.16 km/h, ...'

In a notebook, ``StartupExplorer("paper").show()`` displays the sliders and, below them,
the start-up figure of the parameter set (the paper's Fig. 4,
:func:`derivation.present.plots.startup_figure`). Moving a slider runs
:func:`derivation.simulation.simulate` with the slider values, puts the new signals into
the lines of the same figure (:func:`~derivation.present.plots.update_startup_figure`:
no axes are re-created) and replaces the figure's PNG in the output through an IPython
display handle. The figure is a plain matplotlib ``Figure``, not one of pyplot's, so the
notebook shows it once, where ``show`` puts it. Without a live kernel (a static page) the
sliders do not render but the figure of the default state does. The time per update
(simulate + draw) is measured by ``benchmarks/bench_sliders.py``; the budget is 100 ms.

ipywidgets and IPython are imported only by :meth:`StartupExplorer.widget` and
:meth:`StartupExplorer.show`.
"""

from __future__ import annotations

import io

from ..models.params import Params, load_params
from ..simulation import Results, simulate
from .plots import startup_figure, update_startup_figure

__all__ = ["SLIDERS", "StartupExplorer"]

#: the sliders: parameter name -> (label, minimum, maximum, step); SI units (rpm, per
#: mille where the name says so)
SLIDERS = {
    "i_g": ("gear ratio i_g", 1.0, 6.0, 0.05),
    "m_t": ("mass m_t (kg)", 30000.0, 90000.0, 500.0),
    "gradient_permille": ("gradient (per mille)", -20.0, 40.0, 1.0),
    "t_ramp": ("throttle ramp (s)", 0.0, 10.0, 0.5),
}


class StartupExplorer:
    """One start-up figure and the sliders that re-simulate and redraw it.

    Parameters
    ----------
    params : Params or str
        The parameter set the sliders start from (a name or path for
        :func:`~derivation.models.params.load_params`).
    t_end : float
        Simulated time per update (s).
    figsize, dpi :
        Size and resolution of the figure (its PNG rendering is most of an update's time).
    """

    def __init__(self, params="paper", t_end: float = 60.0, figsize=(9.0, 5.5), dpi=80):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.params = params if isinstance(params, Params) else load_params(params)
        for name, (label, low, high, _) in SLIDERS.items():
            value = getattr(self.params, name)
            if not low <= value <= high:
                raise ValueError(f"{name} = {value:g} of the parameter set is outside the "
                                 f"slider range {low:g} ... {high:g} ({label})")
        self.t_end = t_end
        self.dpi = dpi
        self.results = self._simulate(self.params)
        # a fixed layout: matplotlib's constrained layout would cost more per redraw than
        # the whole simulation (it measures every tick label again); a canvas of its own
        # keeps the renderer and its text metrics cached between redraws
        self.figure = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.figure)
        startup_figure(self.results, detail_s=None, fig=self.figure)
        self.figure.subplots_adjust(left=0.09, right=0.88, bottom=0.09, top=0.94, hspace=0.08)
        self._handle = None
        self._status = None

    def _simulate(self, params: Params) -> Results:
        return simulate(params, t_end=self.t_end)  # a stall shows in summary()

    def update(self, **values) -> Results:
        """Simulate with ``values`` (slider parameters) changed and redraw the lines."""
        unknown = sorted(set(values) - set(SLIDERS))
        if unknown:
            raise ValueError(f"not a slider parameter: {', '.join(unknown)}; "
                             f"expected some of {', '.join(SLIDERS)}")
        self.results = self._simulate(self.params.replace(**values))
        update_startup_figure(self.figure, self.results)
        return self.results

    def png(self) -> bytes:
        """The figure as PNG, as the notebook shows it (fast zlib level: a redraw is
        sent once, not stored)."""
        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png", dpi=self.dpi,
                            pil_kwargs={"compress_level": 1})
        return buffer.getvalue()

    def summary(self) -> str:
        """One line on the current run: final speed, peak tractive effort, adhesion."""
        res, m = self.results, self.results.metrics
        if res.status != "ok":
            return res.message
        verdict = "within" if m["adhesion_ok"] else "EXCEEDS"
        return (f"final speed {m['final_speed_kmh']:.2f} km/h, peak tractive effort "
                f"{m['max_tractive_effort_kN']:.0f} kN ({verdict} the adhesion limit of "
                f"{m['adhesion_limit_kN']:.0f} kN)")

    def widget(self):
        """The sliders (ipywidgets ``FloatSlider``, updated on release) and a status line."""
        import ipywidgets as widgets

        sliders = [widgets.FloatSlider(value=float(getattr(self.params, name)), min=low,
                                       max=high, step=step, description=label,
                                       continuous_update=False,
                                       style={"description_width": "11em"},
                                       layout={"width": "34em"})
                   for name, (label, low, high, step) in SLIDERS.items()]
        self._sliders = dict(zip(SLIDERS, sliders, strict=True))
        self._status = widgets.Label(value=self.summary())
        for slider in sliders:
            slider.observe(self._changed, names="value")
        return widgets.VBox([*sliders, self._status])

    def show(self) -> None:
        """Display the sliders and, below them, the figure (in a notebook)."""
        from IPython.display import Image, display

        display(self.widget())
        self._handle = display(Image(data=self.png(), format="png"), display_id=True)

    def _changed(self, change) -> None:
        from IPython.display import Image

        self.update(**{name: slider.value for name, slider in self._sliders.items()})
        self._status.value = self.summary()
        if self._handle is not None:
            self._handle.update(Image(data=self.png(), format="png"))
