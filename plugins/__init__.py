"""The laws, relations and scenarios granosc ships.

Installed as ``granosc_plugins``.  Each module is an ordinary granosc plugin,
registered through the same hooks as third-party plugins; see
``docs/plugin-guide.md``.
"""
