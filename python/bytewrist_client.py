"""The Python client under its first name: `import bytewrist_client` is the blocking client
bytewrist.client (the package in python/bytewrist/), for programs written against that name."""

from bytewrist.client import *  # noqa: F401,F403
from bytewrist.client import __all__  # noqa: F401
