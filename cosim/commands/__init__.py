"""Subcommand plug-ins of ``selfsense``: each module defines ``register(subparsers)``.

Modules whose name starts with ``_`` are shared helpers, not commands.
"""
