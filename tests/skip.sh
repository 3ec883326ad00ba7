# SPDX-License-Identifier: MIT
# The bash tests' way to skip, with the rule of tests/skip.h: with VMP_REQUIRE_ALL=1 a skip fails
# instead, unless VMP_ALLOW_SKIP (comma-separated) declares its tag.
#   source tests/skip.sh; vmp_skip slurm "sbatch is not installed"   prints "SKIPPED: [slurm] ..." (the
#   entry's SKIP_REGULAR_EXPRESSION makes ctest report a skip) and exits 0, or fails under the rule.
vmp_skip() {
  local tag="$1" reason="$2"
  if [ -n "${VMP_REQUIRE_ALL:-}" ] && [ "${VMP_REQUIRE_ALL}" != 0 ] && [[ ",${VMP_ALLOW_SKIP:-}," != *",$tag,"* ]]; then
    echo "FAILED: would skip [$tag] but VMP_REQUIRE_ALL=1 and VMP_ALLOW_SKIP does not declare it: $reason" >&2
    exit 1
  fi
  echo "SKIPPED: [$tag] $reason"
  exit 0
}
