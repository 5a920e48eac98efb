"""Tools around the evaluation maths: trajectory file readers, plots, the `vogen eval` command.

Importing this package is cheap (no numpy/matplotlib at import time).
"""
