/* status.c - status strings and the library version. */
#include "humpdyn/humpdyn.h"

const char *hd_strerror(int status) {
  switch (status) {
  case HD_OK: return "success";
  case HD_STOPPED: return "stopped by a callback";
  case HD_EINVAL: return "invalid argument";
  case HD_ENOMEM: return "out of memory";
  case HD_EDIVERGED: return "the state blew up (diverged: non-finite or beyond its bound)";
  case HD_EOUTSIDE: return "the state left the model's physical range (stopped: --stop-outside)";
  case HD_ENOCONV: return "the iteration did not converge";
  case HD_ESTEPSIZE: return "step size below round-off: the tolerance cannot be met";
  case HD_EMAXSTEPS: return "too many steps inside one smooth segment";
  case HD_EROOTS: return "the static equilibrium has no unique positive root";
  case HD_ESINK: return "an output callback failed";
  case HD_EIO: return "input/output error";
  case HD_EINTERRUPTED: return "interrupted";
  default: return "unknown status";
  }
}

const char *hd_version(void) { return HD_VERSION_STRING; }
