# Prints the packages that `apt-get install -s` (simulate) would UPGRADE, one per line.
#
#   apt-get install -s PKG... | awk -f scripts/apt_upgrades.awk
#
# apt's simulation writes one line per package it would unpack:
#   new install:  Inst NAME (NEW-VERSION ARCHIVE [ARCH])
#   upgrade:      Inst NAME [OLD-VERSION] (NEW-VERSION ARCHIVE [ARCH])
#   reinstall:    Inst NAME [OLD-VERSION] (SAME-VERSION ...)   (also replaces an installed package)
# so an installed package is replaced exactly when the token after the name is "[OLD-VERSION]".
# (The "[ARCH]" inside the parentheses ends every line and must not count: the old test
# /^Inst .*\[/ matched it and called every new install an upgrade.)
$1 == "Inst" && $3 ~ /^\[/ { print $2 }
