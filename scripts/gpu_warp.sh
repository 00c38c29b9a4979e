# Sourced by the GPU jobs: warp-lang from the two parts that gpu_lease.sh keeps in /tmp/wp (calls 2 and 3 carry
# .wp/p1 and .wp/p2, shared/scripts/warp-parts.sh), unpacked to /tmp/site-warp; waits up to 3 min for them.
for i in $(seq 90); do [ -f /tmp/wp/p1.part ] && [ -f /tmp/wp/p2.part ] && break; sleep 2; done
cat /tmp/wp/p1.part /tmp/wp/p2.part > /tmp/warp.zip && mkdir -p /tmp/site-warp && (cd /tmp/site-warp && unzip -q -o /tmp/warp.zip)
log "warp-lang unpacked rc=$?"
