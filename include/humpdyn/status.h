/**
 * @file status.h
 * @brief Status codes of libhumpdyn.
 *
 * One enum for the whole library: 0 is success, negative values are errors,
 * positive values are informational (an event was reached). Every fallible
 * function returns an `int` holding one of these values.
 */
#ifndef HUMPDYN_STATUS_H
#define HUMPDYN_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum hd_status {
  HD_OK = 0,            /**< success */
  HD_STOPPED = 1,       /**< a sink callback asked to stop early (not an error) */
  HD_EINVAL = -1,       /**< invalid argument or parameter (message in caller buffer) */
  HD_ENOMEM = -2,       /**< allocation failed */
  HD_EDIVERGED = -3,    /**< the state blew up: non-finite or beyond its bound (docs/physics.md §8) */
  HD_ESTEPSIZE = -4,    /**< adaptive step size fell below the round-off floor */
  HD_EMAXSTEPS = -5,    /**< too many steps inside one smooth segment */
  HD_EROOTS = -6,       /**< static equilibrium has no or several positive roots */
  HD_ESINK = -7,        /**< a sink callback reported an error */
  HD_EIO = -8,          /**< input/output failure (io layer only) */
  HD_EINTERRUPTED = -9, /**< interrupted by a signal (io/cli layer only) */
  HD_EOUTSIDE = -10,    /**< the state left the model's physical range and the run was
                             asked to stop there (docs/physics.md §8) */
  HD_ENOCONV = -11      /**< an iteration did not converge (Newton on a periodic orbit) */
} hd_status;

/** Human-readable, static string for a status code (never NULL). */
const char *hd_strerror(int status);

#ifdef __cplusplus
}
#endif
#endif
