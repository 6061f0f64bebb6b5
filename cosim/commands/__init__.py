"""Subcommand plug-ins of ``selfsense``: each module defines ``register(subparsers)``."""
