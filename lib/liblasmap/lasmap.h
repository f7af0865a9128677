/**
 * @file lasmap.h
 * @brief Umbrella header of liblasmap: include this one.
 */
#ifndef LASMAP_H
#define LASMAP_H

#include "lasmap/common.h"
#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/scan.h"
#include "lasmap/histogram.h"
#include "lasmap/xcorr.h"
#include "lasmap/align.h"
#include "lasmap/carmen.h"
#include "lasmap/trajectory.h"
#include "lasmap/graph.h"
#include "lasmap/map.h"
#include "lasmap/export.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"
#include "lasmap/raycast.h"
#include "lasmap/lms-model.h"
#include "lasmap/pca.h"
#include "lasmap/input.h"
#include "lasmap/output.h"
#include "lasmap/protocol.h"
#include "lasmap/client.h"
#include "lasmap/mapper.h"
#include "lasmap/tracker.h"

#endif
