"""Compiled-code infrastructure shared by the solvers: numba's disk cache keyed on kernel groups, the groups and their warm-up, thread set-up, and the one dense LU and Brent root finder."""
