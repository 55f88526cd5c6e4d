# SPDX-License-Identifier: MIT
# Sourced by the benchmarks that count bytes on lo (security_cost.sh, wire_cost.sh). As root it
# runs the calling script again in a private network namespace, whose lo (brought up) carries that
# benchmark only, with FAP_IN_NETNS=1; then says which of the two it is (SHARED_LO_WARNING says
# what a run on the shared lo cannot measure).
if [ "${FAP_IN_NETNS:-0}" != 1 ] && [ "$(id -u)" -eq 0 ] && command -v unshare >/dev/null; then
  exec env FAP_IN_NETNS=1 unshare -n bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi
if [ "${FAP_IN_NETNS:-0}" = 1 ]; then
  echo "# private network namespace: lo carries this benchmark only"
else
  echo "# WARNING: not root, shared lo: ${SHARED_LO_WARNING:?}"
fi
