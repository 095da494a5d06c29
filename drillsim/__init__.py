"""drillsim: coupled axial-torsional dynamics of horizontal drillstrings with wellbore
stick-slip friction, after Sarker, Rideout & Butt (2017), J. Petroleum Sci. Eng. 150."""

__version__ = "0.1.0"
