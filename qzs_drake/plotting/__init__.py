"""Plotting of results, one module per subject; no function sets a matplotlib backend.

Each function draws into the ``ax`` / ``axes`` / ``fig`` it is given (or into a new
``matplotlib.figure.Figure`` made without pyplot, so a notebook's inline backend is left
alone) and returns what it drew; saving is the caller's (the command-line programs save).
"""
