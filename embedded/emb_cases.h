/**
 * @file emb_cases.h
 * @brief The compiled-in case table of the harness: parameter vectors of the problem
 *        the harness is built for (layout of its header), written by embedded/emb.py.
 */
#ifndef EMB_CASES_H
#define EMB_CASES_H

#include "mpc_runtime.h"

extern const int emb_n_cases;               /**< rows of emb_cases */
extern const double emb_cases[][MPC_NP];    /**< one parameter vector per row */

#endif /* EMB_CASES_H */
