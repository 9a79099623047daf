"""The version of sphflume (pyproject.toml says the same), in a module of its own so that any module
can name it without loading the package's API.
"""

__version__ = "0.1.0"
