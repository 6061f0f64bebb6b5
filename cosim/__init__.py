"""selfsense.cosim: the application layer.

Owns the command line, reading and checking TOML files, writing result files, plots,
the monolithic reference model, calibration and sweeps. It calls the libraries
``fem``, ``arm`` and ``fmus``, which never import it.
"""

__all__: list[str] = []
