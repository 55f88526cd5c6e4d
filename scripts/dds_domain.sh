# SPDX-License-Identifier: MIT
# Sourced by the bench and soak scripts: hold_dds_domain sets $domain to a DDS domain that no
# other fapcast test, bench or soak on this machine holds, and keeps it until this shell exits.
# The same flock files as tests/support/dds_domain.hpp ($TMPDIR/fapcast-dds-domains), so a bench
# run beside ctest never shares a domain with a test (pid % N could).
hold_dds_domain() {
  local dir="${TMPDIR:-/tmp}/fapcast-dds-domains" i d fd
  mkdir -p "$dir" && chmod 0777 "$dir" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    d=$((1 + ($$ + i) % 100))  # 1..100: Cyclone's ports stay below the ephemeral range
    exec {fd}>>"$dir/domain-$d.lock" || continue
    if flock -n "$fd"; then
      domain=$d  # the descriptor stays open (children inherit it): the lock lasts the run
      return 0
    fi
    exec {fd}>&-
  done
  echo "no free DDS domain in 1..100 (locks in $dir)" >&2
  return 1
}
