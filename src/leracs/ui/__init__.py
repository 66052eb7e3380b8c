"""User interfaces over :mod:`leracs.session`: the terminal chat and the web app."""
