# Shared by scripts/demo and scripts/test: install what is missing, configure, build.
# Sourced, not run. Works as root, or as a user with sudo.

GYROCAL_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
GYROCAL_BUILD="${GYROCAL_BUILD:-$GYROCAL_ROOT/build}"

# Debian package names, one per need (docs/development.md "Dependencies" says why each is here).
GYROCAL_PACKAGES=(
    cmake ninja-build g++ pkg-config
    libboost-dev libcli11-dev libmodbus-dev libserial-dev libspdlog-dev libyaml-cpp-dev
    nlohmann-json3-dev libsqlite3-dev libssl-dev
    libcairo2-dev fonts-dejavu-core fonts-noto-cjk poppler-utils python3
    libxml2-dev libxml2-utils
    libgtest-dev libgmock-dev
    mbpoll sqlite3 prometheus
    chromium chromium-driver python3-selenium
    scdoc man-db dpkg-dev lintian mmdebstrap
)

gyrocal_log() { printf '==> %s\n' "$*" >&2; }

gyrocal_as_root() {
    if [ "$(id -u)" -eq 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo "$@"
    else
        gyrocal_log "need root (or sudo) to run: $*"
        return 1
    fi
}

# Installs the packages that are not installed yet; says nothing when all are there.
gyrocal_ensure_packages() {
    local missing=() pkg
    for pkg in "${GYROCAL_PACKAGES[@]}"; do
        if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
            missing+=("$pkg")
        fi
    done
    if [ "${#missing[@]}" -eq 0 ]; then
        return 0
    fi
    gyrocal_log "installing: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    gyrocal_as_root apt-get update -qq
    gyrocal_as_root apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Configures (once) and builds with two jobs; warnings are errors here so they stay at zero.
# GYROCAL_CMAKE_ARGS (an array) adds options to the first configure, e.g. the sanitizers.
gyrocal_build() {
    local generator=() launcher=()
    command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
    # The sanitizer folders rebuild everything once; a shared ccache makes the second time cheap.
    command -v ccache >/dev/null 2>&1 &&
        launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
    if [ ! -f "$GYROCAL_BUILD/CMakeCache.txt" ]; then
        gyrocal_log "configuring $GYROCAL_BUILD"
        cmake -S "$GYROCAL_ROOT" -B "$GYROCAL_BUILD" "${generator[@]}" "${launcher[@]}" \
            -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGYROCAL_WERROR=ON \
            "${GYROCAL_CMAKE_ARGS[@]}" >/dev/null
    fi
    gyrocal_log "building"
    cmake --build "$GYROCAL_BUILD" -j"${GYROCAL_JOBS:-2}"
}
