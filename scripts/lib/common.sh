# shellcheck shell=bash
# Shared by scripts/setup, scripts/demo and scripts/test. Source it; do not run it.

# The repository root (the folder holding scripts/).
pmf_repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export pmf_repo

# Cache root for downloads, converted models and photos. Same rule as
# modules/core/include/pmf/core/paths.h, so the binaries find what setup put there:
# $PMF_CACHE_DIR, else $XDG_CACHE_HOME/pmf, else $HOME/.cache/pmf.
pmf_cache_root() {
  if [[ -n "${PMF_CACHE_DIR:-}" ]]; then
    printf '%s\n' "$PMF_CACHE_DIR"
  elif [[ -n "${XDG_CACHE_HOME:-}" ]]; then
    printf '%s\n' "$XDG_CACHE_HOME/pmf"
  else
    printf '%s\n' "$HOME/.cache/pmf"
  fi
}

# ccache for every build tree, kept in the cache root so a fresh clone (CI)
# compiles only what changed. Paths are hashed relative to the checkout and
# the build dir is not hashed, so two clones share entries.
pmf_ccache_env() {
  if command -v ccache >/dev/null; then
    export CCACHE_DIR="${CCACHE_DIR:-$(pmf_cache_root)/ccache}"
    export CCACHE_BASEDIR="$pmf_repo"
    export CCACHE_NOHASHDIR=1
    export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-8G}"
  fi
}

# pmf_configure DIR [cmake -D... arguments]: configures DIR with Ninja (and
# ccache when installed) unless it already has a build.ninja. build.ninja,
# not CMakeCache.txt: CMake writes its cache even when configuring fails,
# and a failed configure must be retried next run.
pmf_configure() {
  local dir="$1"
  shift
  [[ -f "$dir/build.ninja" ]] && return 0
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  local log
  log="$(mktemp "${TMPDIR:-/tmp}/pmf-configure.XXXXXX.log")"
  if ! cmake -S "$pmf_repo" -B "$dir" -G Ninja "${launcher[@]}" "$@" >"$log" 2>&1; then
    tail -n 40 "$log" >&2
    printf 'cmake configure of %s failed (full log: %s)\n' "$dir" "$log" >&2
    return 1
  fi
  mv "$log" "$dir/setup-configure.log"
}

# The nginx binary of the fleet's load balancer (issue 22), printed: $PMF_NGINX,
# else the one scripts/setup unpacks from Debian's package into the cache,
# else nginx on PATH. Returns 1 when there is none.
pmf_nginx() {
  local candidate
  for candidate in "${PMF_NGINX:-}" "$(pmf_cache_root)/nginx/usr/sbin/nginx" "$(command -v nginx || true)"; do
    [[ -n "$candidate" && -x "$candidate" ]] && printf '%s\n' "$candidate" && return 0
  done
  return 1
}
