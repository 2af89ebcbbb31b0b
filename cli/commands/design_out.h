/*
 * design_out.h - what `design` and `paper` write about hump design candidates: the CSV
 * of all candidates, the ranking, and one feasibility map per height.
 */
#ifndef HUMPDYN_CLI_DESIGN_OUT_H
#define HUMPDYN_CLI_DESIGN_OUT_H

#include <stdio.h>

#include "humpdyn/design.h"

/** CSV header of the candidates table. */
void design_csv_header(FILE *fp);
/** One candidate row (empty fields for values that are not finite). */
void design_csv_row(FILE *fp, const hd_design_candidate *c);
/** Sort order of the short list: by verdict (good first, hd_design_verdict's order), then
 *  objective descending, then index. */
int design_rank_cmp(const void *a, const void *b);
/** The file of the map at height @p height_mm: PREFIX_H<h>.EXT (into @p buf). */
char *design_map_path(char *buf, size_t len, const char *prefix, double height_mm,
                      const char *ext);
/**
 * One map of the objective over S x duty per height (not periodic: hatched grey; feasible but
 * not good: a cross), written to
 * PREFIX_H<h>.EXT for each of the @p next extensions ("png", "svg", "pdf"). @p c holds all
 * candidates in index order. @return 0 or -1 with a message in @p err.
 */
int design_maps(const char *prefix, const char *const *exts, size_t next,
                const hd_design_config *dc, const hd_design_candidate *c, char *err,
                size_t errlen);

#endif
