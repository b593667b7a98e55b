#!/bin/bash
# Install warp-lang into $HOME/site from the parts copied to $HOME/dw by earlier calls:
# either wx.* (an xz tar of the unpacked wheel, 4 parts of ~25 MiB: see README) or part.* (the
# wheel as ../shared/tools/device-wheels.sh splits it).
set -e
[ -d $HOME/site/warp ] && exit 0
mkdir -p $HOME/site
if ls $HOME/dw/wz.* >/dev/null 2>&1; then
  cat $HOME/dw/wz.* | xz -d | tar -C $HOME/site -xf -
elif ls $HOME/dw/wy.* >/dev/null 2>&1; then
  cat $HOME/dw/wy.* | xz -d | tar -C $HOME/site -xf -
elif ls $HOME/dw/wx.* >/dev/null 2>&1; then
  cat $HOME/dw/wx.* | xz -d | tar -C $HOME/site -xf -
else
  cat $HOME/dw/part.* | tar -C $HOME/dw -xf -
  python3 -m pip install -q --no-index --no-deps --no-compile --target $HOME/site $HOME/dw/*.whl
fi
