#!/usr/bin/env bash
# Makes Debian's chromium available for the browser test (tests/docgen/test_browser.py).
# Installs it with apt-get when this runs as root on Debian; otherwise says how, loudly.
# It never fails the build: without a browser, the browser test is skipped and says so.
if command -v chromium >/dev/null 2>&1; then
  exit 0
fi
if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "installing Debian's chromium for the browser test ..." >&2
  if (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
      >/dev/null 2>&1; then
    exit 0
  fi
fi
echo "WARNING: chromium is not installed, so the browser test will be SKIPPED." >&2
echo "WARNING: install it with: sudo apt-get install chromium" >&2
exit 0
