#!/bin/sh
# Entry point of the mpm-service image.
#   (no arguments)     mpmd --listen 0.0.0.0:$MPMD_PORT --data-dir $MPMD_DATA_DIR
#                      (defaults 50051 and /data, the image's volume)
#   --flag ...         mpmd with those flags added; --listen and --data-dir as above unless
#                      given (MPMD_DATA_DIR= empty: no --data-dir, sessions in memory only)
#   COMMAND ...        run COMMAND as it is (mpmctl ..., mpmd ..., sh)
# mpmd is exec'd: it is PID 1 and gets `docker stop`'s SIGTERM itself.
set -eu

if [ "$#" -gt 0 ] && [ "${1#-}" = "$1" ]; then
  exec "$@"
fi

has_listen=no has_data_dir=no
for arg in "$@"; do
  case "$arg" in
    --listen|--listen=*) has_listen=yes ;;
    --data-dir|--data-dir=*) has_data_dir=yes ;;
  esac
done
data_dir=${MPMD_DATA_DIR-/data}
if [ "$has_data_dir" = no ] && [ -n "$data_dir" ]; then
  set -- --data-dir "$data_dir" "$@"
fi
if [ "$has_listen" = no ]; then
  set -- --listen "0.0.0.0:${MPMD_PORT:-50051}" "$@"
fi
exec mpmd "$@"
