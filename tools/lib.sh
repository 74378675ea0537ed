# Shared by the tools/ scripts (sourced, not run).

# Runs a command as root: directly when we are root, through `sudo -n`
# otherwise; fails with a message naming the command when neither works.
sudo_if_needed() {
    if [ "$(id -u)" -eq 0 ]; then
        "$@"
    elif command -v sudo >/dev/null 2>&1; then
        sudo -n "$@"
    else
        echo "$(basename "$0"): need root (or sudo) to run: $*" >&2
        return 1
    fi
}
