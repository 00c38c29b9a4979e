# Sourced by the GPU jobs: warp-lang from the four parts that gpu_lease.sh keeps in /tmp/wp (calls 2 to 5 carry
# .wp/w1 .. .wp/w4, which gpu_prepare.sh makes from shared/scripts/warp-parts.sh's two), unpacked to
# /tmp/site-warp once; waits up to 3 min for them.
if [ -f /tmp/site-warp/warp/__init__.py ]; then
  log "warp-lang already unpacked"
else
  for i in $(seq 90); do [ -f /tmp/wp/w1.part ] && [ -f /tmp/wp/w2.part ] && [ -f /tmp/wp/w3.part ] && [ -f /tmp/wp/w4.part ] && break; sleep 2; done
  # the device image has no unzip (2026-12-21's lease: rc 127): Python's zipfile unpacks the wheel
  cat /tmp/wp/w1.part /tmp/wp/w2.part /tmp/wp/w3.part /tmp/wp/w4.part > /tmp/warp.zip && rm -rf /tmp/site-warp.tmp \
    && python3 -c "import zipfile; zipfile.ZipFile('/tmp/warp.zip').extractall('/tmp/site-warp.tmp')" \
    && rm -rf /tmp/site-warp && mv /tmp/site-warp.tmp /tmp/site-warp
  log "warp-lang unpacked rc=$?"
fi
