/* cranesim.h - the public API of cranesim in one include (layer: fit): a
 * program that embeds the engine (a model, a simulation, its metrics) or
 * runs a study (sweep, tune, fit) includes this, or the headers below one
 * by one, with -I include/cranesim, and links build/<variant>/libcranesim.a.
 * Every other header is private to its layer (beside its .c files). */
#ifndef CRANESIM_H
#define CRANESIM_H

#include "cs_status.h"
#include "cs_version.h"
#include "cs_model.h"
#include "cs_data.h"
#include "cs_params.h"
#include "cs_metrics.h"
#include "cs_sim.h"
#include "cs_rig.h"
#include "cs_files.h"
#include "cs_csv.h"
#include "cs_config.h"
#include "cs_timeseries.h"
#include "cs_results.h"
#include "cs_report.h"
#include "cs_synth.h"
#include "cs_record.h"
#include "cs_study.h"
#include "cs_batch.h"
#include "cs_mpi.h"
#include "cs_simulate.h"
#include "cs_rig_experiments.h"
#include "cs_optim.h"

#endif
