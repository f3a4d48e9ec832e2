# Sourced by the shell tests: check DESCRIPTION COMMAND... runs the command quietly, counts it as
# passed or failed, and on failure prints the description and the command's last output lines.
# The test ends with `check_summary NAME`, which prints the counts and fails if any check did.
fail=0; passed=0
check() {
  local what=$1; shift
  if "$@" >"$T/check.log" 2>&1; then
    passed=$((passed+1))
  else
    echo "FAIL: $what"; tail -20 "$T/check.log"; fail=$((fail+1))
  fi
}
check_summary() {
  echo "$1: $passed passed, $fail failed"
  [ "$fail" -eq 0 ]
}
