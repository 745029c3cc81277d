# Shared by demo.sh, test.sh and bench.sh: installs the Debian packages identune builds
# with, only those missing, quietly; prints nothing when everything is present.
IDENTUNE_PACKAGES=(
  cmake make gcc g++ pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libgoogle-glog-dev libfmt-dev libcli11-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)

identune_install_packages() {
  local missing=() package
  for package in "${IDENTUNE_PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
      missing+=("$package")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "identune: installing ${missing[*]}" >&2
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
}

identune_jobs() { nproc 2>/dev/null || echo 2; }

# Configures the release preset and builds one target, quietly.
identune_build_release() {
  cmake --preset release >/dev/null
  cmake --build --preset release --target "$1" -j "$(identune_jobs)" >/dev/null
}
