"""The application: the command line, problem files, results on disk and the book.

* :mod:`.cli` -- ``scmpaper render | reproduce | references | solve``;
* :mod:`.problem_files` -- design problems described in TOML;
* :mod:`.results` -- result tables with their metadata (``data/``);
* :mod:`.notebooks` -- reading, executing and summarising the percent scripts;
* :mod:`.references` -- the executed nbval references;
* :mod:`.book` -- the book (Sphinx + MyST-NB, sources in ``book/``) built into ``site/``;
* :mod:`.sphinx_ext` -- the book's Sphinx extension (offline assets, kernels, cards, report).
"""
