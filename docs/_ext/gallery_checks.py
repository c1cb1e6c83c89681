"""The gallery's figure check: sphinx-gallery's matplotlib scraper, after checking that
every figure an example draws is labelled.

A figure passes when it has a colour bar or a legend, every colour bar names its quantity
and, in parentheses, its unit or scale (``"geodesic distance (mm)"``), every axes has a
title, and every axes that shows its axis has its axis labels (x, y, and z in 3-D). An example whose figure fails stops the build with the
example and the axes named. Referenced by name in ``conf.py`` (``image_scrapers``) so that
the configuration stays picklable; ``tests/test_docs_site.py`` runs :func:`figure_problems`
on the figures of each gallery script.
"""

from __future__ import annotations


def figure_problems(fig: object) -> list[str]:
    """What is missing from a matplotlib figure's labels (empty when it is labelled)."""
    problems = []
    colorbars = [ax for ax in fig.axes if getattr(ax, "_colorbar", None) is not None]
    legends = [ax for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    if not colorbars and not legends:
        problems.append("no colour bar and no legend")
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        if ax in colorbars:
            label = ax.get_ylabel() or ax.get_xlabel()
            if not label:
                problems.append(f"colour bar {k} has no label (quantity and unit)")
            elif not ("(" in label and label.rstrip().endswith(")")):
                problems.append(f"colour bar {k} ({label!r}) names no unit in parentheses")
            continue
        if not ax.get_title():
            problems.append(f"axes {k} has no title")
        if ax.axison:
            labels = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
            if not all(labels):
                problems.append(f"axes {k} ({ax.get_title()!r}) lacks an axis label")
    return problems


def labelled_matplotlib_scraper(block: object, block_vars: dict, gallery_conf: dict, **kwargs: object) -> str:
    """Check the open figures' labels, then scrape them as sphinx-gallery does."""
    import matplotlib.pyplot as plt
    from sphinx_gallery.scrapers import matplotlib_scraper

    for num in plt.get_fignums():
        problems = figure_problems(plt.figure(num))
        if problems:
            raise RuntimeError(f"{block_vars.get('src_file')}: figure {num} is not labelled: {'; '.join(problems)}")
    return matplotlib_scraper(block, block_vars, gallery_conf, **kwargs)
