"""ppj_service: the HTTP service of ppj (`ppj serve`), serving every algorithm of ppj.ALGORITHMS (pj-1, the
progressive jittered sequence, pmj02-1, the progressive (0,2)-sequence, and sobol-1, Owen-scrambled Sobol' in four
dimensions) on its own HTTP/1.1 layer.

`main(argv)` runs the server; `create_app(settings)` builds the ASGI app; `Settings` is its configuration.
"""

from .app import create_app
from .server import main
from .settings import Settings, SettingsError, load_settings

__all__ = ["Settings", "SettingsError", "create_app", "load_settings", "main"]
