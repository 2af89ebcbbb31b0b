/**
 * @file io.h
 * @brief The io layer of humpdyn, one header for all of it: settings (INI, --set,
 *        defaults; humpdyn/settings.h), atomic output files (humpdyn/outfile.h), CSV
 *        (humpdyn/csv.h), JSON summaries (humpdyn/summary.h) and figures
 *        (humpdyn/figure.h).
 *
 * Everything here uses only the public library headers; all file and text I/O of the
 * project lives in this layer or in cli/. Nothing here keeps state in globals: every
 * function works on caller storage and is safe to call from several threads on
 * distinct objects. Figures serialise their PLplot calls under one process-wide lock.
 */
#ifndef HUMPDYN_IO_H
#define HUMPDYN_IO_H

#include "humpdyn/csv.h"
#include "humpdyn/figure.h"
#include "humpdyn/outfile.h"
#include "humpdyn/settings.h"
#include "humpdyn/summary.h"

#endif
