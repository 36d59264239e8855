"""The tests: one folder per layer of the package (tests/cellmapping/ tests
scmpaper/cellmapping/, ...), the cross-cutting ones (layers, docstrings, notebooks, the
browser, the reproduction) at the top. Folders are packages so that two test files may
share a name in different layers."""
