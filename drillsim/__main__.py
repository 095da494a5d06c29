"""`python -m drillsim ...`: the same command line as the `drillsim` console script."""

from drillsim.cli import app

if __name__ == "__main__":
    app(prog_name="drillsim")
