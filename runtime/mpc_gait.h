/**
 * @file mpc_gait.h
 * @brief Gait scheduler with the MIT OffsetDurationGait semantics.
 *
 * A gait has `segments` segments per cycle (one segment = one MPC step, dt_MPC) and,
 * per leg (FR, FL, HR, HL), an offset and a stance duration in segments. The scheduler
 * counts control ticks; `iterations_per_segment` ticks (13 in the MIT controller) make
 * one segment. At MPC step i of the horizon, with the current segment k, leg b is in
 * stance when ((k + i + 1) mod segments - offset_b) mod segments < duration_b.
 * Problem-independent: works for any horizon. Nothing allocates or prints.
 */
#ifndef MPC_GAIT_H
#define MPC_GAIT_H

/** Named gaits of the MIT controller. */
typedef enum mpc_gait_id {
    MPC_GAIT_TROTTING = 0,
    MPC_GAIT_TROT_RUNNING = 1,
    MPC_GAIT_BOUNDING = 2,
    MPC_GAIT_PRONKING = 3,
    MPC_GAIT_PACING = 4,
    MPC_GAIT_GALLOPING = 5,
    MPC_GAIT_WALKING = 6,
    MPC_GAIT_STANDING = 7,
    MPC_GAIT_COUNT = 8,
    MPC_GAIT_CUSTOM = 100 /**< offsets and durations given by the caller */
} mpc_gait_id;

#define MPC_GAIT_MAX_SEGMENTS 1000 /**< most segments a custom gait may have */

/** @brief Scheduler state. */
typedef struct mpc_gait {
    int id;                     /**< ::mpc_gait_id */
    int segments;               /**< segments per cycle */
    int offsets[4];             /**< per leg, in segments */
    int durations[4];           /**< per leg stance duration, in segments */
    int iterations_per_segment; /**< control ticks per segment (MPC step) */
    long iteration;             /**< control ticks since the gait started */
} mpc_gait;

/** @brief Per-leg timing at the current tick (times in seconds). */
typedef struct mpc_gait_state {
    int contact[4];             /**< 1 = stance now */
    double stance_phase[4];     /**< 0..1 in stance, 0 in swing (MIT getContactState) */
    double swing_phase[4];      /**< 0..1 in swing, 0 in stance (MIT getSwingState) */
    double stance_duration[4];  /**< seconds of stance per cycle */
    double swing_duration[4];   /**< seconds of swing per cycle */
    double time_remaining[4];   /**< seconds left in the current stance or swing */
    double cycle_phase;         /**< 0..1 phase of the whole cycle */
    int segment;                /**< current segment */
} mpc_gait_state;

/**
 * @brief Starts a named gait.
 * @param iterations_per_segment control ticks per MPC step (> 0; MIT: 13).
 * @return 0, or -1 on a bad id or iteration count (the gait is unchanged).
 */
int mpc_gait_init(mpc_gait *g, int id, int iterations_per_segment);

/**
 * @brief Starts a custom gait: 1 <= segments <= MPC_GAIT_MAX_SEGMENTS,
 *        0 <= offsets < segments, 0 <= durations <= segments.
 * @return 0, or -1 on bad values (the gait is unchanged).
 */
int mpc_gait_custom(mpc_gait *g, int segments, const int offsets[4], const int durations[4],
                    int iterations_per_segment);

/** @brief Advances the scheduler by one control tick. */
void mpc_gait_advance(mpc_gait *g);

/** @brief Current segment k = (iteration / iterations_per_segment) mod segments. */
int mpc_gait_segment(const mpc_gait *g);

/** @brief Writes the MPC contact table for @p horizon steps: table[4 i + leg] in {0, 1}. */
void mpc_gait_table(const mpc_gait *g, int horizon, int *table);

/** @brief Fills @p s with the per-leg timing at the current tick; dt_mpc = one segment [s]. */
void mpc_gait_get_state(const mpc_gait *g, double dt_mpc, mpc_gait_state *s);

/** @brief Name of a named gait ("trotting", ...), "custom", or "unknown". */
const char *mpc_gait_name(int id);

#endif /* MPC_GAIT_H */
