"""The SPH machinery: kernels, neighbour search, the assembled neighbour loops and the term
dispatch.
"""
