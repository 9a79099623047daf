"""`python -m sphflume` runs the command line."""

from sphflume.cli import app

app(prog_name="sphflume")
