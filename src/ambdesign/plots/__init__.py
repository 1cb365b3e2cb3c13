"""Plot functions: ``plot_x(result, *, ax=None) -> Figure``.

They never call ``show()`` nor save files; :func:`ambdesign.io.save_figure`
writes figures. matplotlib is imported inside each function, keeping it off
the start-up path.
"""
