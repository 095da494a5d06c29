"""`python -m drillsim.cli ARGS` is `drillsim ARGS`."""

from drillsim.cli import app

app()
