"""Plotting functions of the library: each draws on a given ``ax=`` or ``fig=`` (or makes
one with pyplot when none is given) and returns it; none selects a backend."""
