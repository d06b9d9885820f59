"""The one function xacro's `$(find PKG)` calls (axiscal's tests; see the README beside)."""
import os


class PackageNotFoundError(KeyError):
    pass


def get_package_share_directory(package_name):
    """PREFIX/share/PACKAGE for the first prefix of AMENT_PREFIX_PATH that has that folder."""
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        share = os.path.join(prefix, "share", package_name)
        if prefix and os.path.isdir(share):
            return share
    raise PackageNotFoundError(
        "package '%s' not found under AMENT_PREFIX_PATH" % package_name)
