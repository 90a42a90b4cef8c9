/* The C ABI from C (and, compiled again, from C++): a session, then misuse — NULL
 * arguments and frees, double frees, freed handles, wrong sizes, NaN.
 * Built with -std=c99 -Wall -Wextra -Werror -pedantic by tests/c_abi.rs, which also
 * runs it under valgrind.
 *
 * usage: abi_smoke MODELS_DIR ADAPTER.byoc FACE.rgb OUT_DIR
 * FACE.rgb: uint32 width, height (little-endian), then width*height RGB8 pixels. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "byoc.h"

static int failures = 0;

#define CHECK(cond, what)                                                        \
    do {                                                                         \
        if (!(cond)) {                                                           \
            char msg_[512];                                                      \
            byoc_last_error(msg_, sizeof msg_);                                  \
            fprintf(stderr, "FAIL %s (line %d; last error: %s)\n", what, __LINE__, msg_); \
            failures++;                                                          \
        }                                                                        \
    } while (0)

#define OK(call) CHECK((call) == BYOC_OK, #call)

static unsigned char *read_rgb(const char *path, uint32_t *w, uint32_t *h, size_t *len) {
    FILE *f = fopen(path, "rb");
    unsigned char hdr[8];
    unsigned char *data;
    if (!f) return NULL;
    if (fread(hdr, 1, 8, f) != 8) { fclose(f); return NULL; }
    *w = (uint32_t)hdr[0] | (uint32_t)hdr[1] << 8 | (uint32_t)hdr[2] << 16 | (uint32_t)hdr[3] << 24;
    *h = (uint32_t)hdr[4] | (uint32_t)hdr[5] << 8 | (uint32_t)hdr[6] << 16 | (uint32_t)hdr[7] << 24;
    *len = (size_t)*w * *h * 3;
    data = (unsigned char *)malloc(*len);
    if (!data || fread(data, 1, *len, f) != *len) { free(data); fclose(f); return NULL; }
    fclose(f);
    return data;
}

static char *adapter_name(const byoc_adapter *a, size_t i) {
    size_t needed = 0;
    char *buf;
    CHECK(byoc_adapter_name(a, i, NULL, 0, &needed) == BYOC_ERR_BUFFER_TOO_SMALL, "name size query");
    buf = (char *)malloc(needed);
    if (buf) OK(byoc_adapter_name(a, i, buf, needed, NULL));
    return buf;
}

static void misuse_without_handles(void) {
    char small[8];
    size_t n;
    byoc_tracker *t = NULL;
    /* NULL frees are no-ops */
    byoc_tracker_free(NULL);
    byoc_adapter_free(NULL);
    byoc_clip_free(NULL);
    byoc_binding_free(NULL);
    byoc_feedback_free(NULL);
    byoc_dataset_free(NULL);
    byoc_trainer_free(NULL);
    /* NULL arguments give a status and a message */
    CHECK(byoc_tracker_new(NULL, NULL, NULL, NULL) == BYOC_ERR_NULL, "NULL out");
    CHECK(byoc_adapter_load(NULL, NULL) == BYOC_ERR_NULL, "NULL path");
    CHECK(byoc_clip_frame_count(NULL, &n) == BYOC_ERR_NULL, "NULL clip");
    CHECK(byoc_dataset_set_mesh(NULL, NULL, NULL, 0, NULL, 0, 0, &n) == BYOC_ERR_NULL, "NULL dataset");
    n = byoc_last_error(small, sizeof small);
    CHECK(n > sizeof small && strlen(small) == sizeof small - 1, "last error truncates and terminates");
    CHECK(byoc_tracker_new("/nonexistent/models", NULL, NULL, &t) != BYOC_OK && t == NULL, "bad models dir, out untouched");
}

int main(int argc, char **argv) {
    byoc_tracker *tracker = NULL;
    byoc_adapter *adapter = NULL;
    byoc_clip *clip = NULL, *again = NULL;
    byoc_binding *binding = NULL;
    byoc_tracker_options opts;
    byoc_face face;
    byoc_frame frame;
    byoc_diagram_row rows[3];
    uint32_t w = 0, h = 0, logged = 9;
    size_t len = 0, outputs = 0, frames = 0, jaw = 0, i, entries = 0, unmatched = 0;
    unsigned char *pixels;
    float *coefs, *features, *values, *values2, *weights;
    char **names, **mesh_names;
    char json[4096];
    int k;

    if (argc != 5) {
        fprintf(stderr, "usage: %s MODELS_DIR ADAPTER FACE.rgb OUT_DIR\n", argv[0]);
        return 2;
    }
    CHECK(byoc_abi_version() == BYOC_ABI_VERSION, "ABI version");
    misuse_without_handles();

    pixels = read_rgb(argv[3], &w, &h, &len);
    if (!pixels) { fprintf(stderr, "cannot read %s\n", argv[3]); return 2; }

    OK(byoc_tracker_options_default(&opts));
    opts.smoothing.kind = BYOC_SMOOTHING_NONE;
    OK(byoc_tracker_new(argv[1], NULL, &opts, &tracker));
    OK(byoc_adapter_load(argv[2], &adapter));
    if (!tracker || !adapter) { fprintf(stderr, "cannot open the tracker or the adapter\n"); return 1; }
    OK(byoc_adapter_output_count(adapter, &outputs));
    OK(byoc_tracker_set_adapter(tracker, adapter));

    coefs = (float *)calloc(outputs, sizeof *coefs);
    values = (float *)calloc(outputs, sizeof *values);
    values2 = (float *)calloc(outputs, sizeof *values2);
    features = (float *)calloc(BYOC_FEATURE_LEN, sizeof *features);
    names = (char **)calloc(outputs, sizeof *names);
    mesh_names = (char **)calloc(outputs, sizeof *mesh_names);
    weights = (float *)calloc(outputs, sizeof *weights);
    if (!coefs || !values || !values2 || !features || !names || !mesh_names || !weights) return 2;

    frame.data = pixels;
    frame.data_len = len;
    frame.width = w;
    frame.height = h;
    frame.stride = w * 3;
    frame.format = BYOC_PIXEL_RGB8;
    frame.bottom_up = 0;
    memset(&face, 0, sizeof face);

    /* wrong sizes and values first: nothing happens */
    CHECK(byoc_tracker_process(tracker, &frame, 0.0, &face, coefs, outputs - 1, NULL, 0, NULL, 0) == BYOC_ERR_BUFFER_TOO_SMALL, "short coefficient buffer");
    frame.data_len = len - 1;
    CHECK(byoc_tracker_process(tracker, &frame, 0.0, &face, coefs, outputs, NULL, 0, NULL, 0) == BYOC_ERR_INVALID_ARGUMENT, "short frame");
    frame.data_len = len;
    CHECK(byoc_tracker_process(tracker, &frame, nan(""), &face, coefs, outputs, NULL, 0, NULL, 0) == BYOC_ERR_INVALID_ARGUMENT, "NaN time");

    /* a session: three frames of the photo, a clip, an adjustment, the preference */
    OK(byoc_clip_new(adapter, NULL, &clip));
    for (k = 0; k < 3; k++) {
        OK(byoc_tracker_process(tracker, &frame, k * 0.04, &face, coefs, outputs, NULL, 0, features, BYOC_FEATURE_LEN));
        CHECK(face.found == 1 && face.coefficient_count == outputs, "face found");
        for (i = 0; i < outputs; i++) CHECK(coefs[i] >= 0.0f && coefs[i] <= 1.0f, "coefficient in [0, 1]");
        OK(byoc_clip_push(clip, k * 0.04, &face, coefs, outputs, features, BYOC_FEATURE_LEN));
    }
    OK(byoc_clip_frame_count(clip, &frames));
    CHECK(frames == 3, "three frames");
    OK(byoc_clip_blendshape_index(clip, "JawOpen", &jaw));
    OK(byoc_clip_adjust(clip, 1, jaw, 0.75f, NULL, &logged));
    CHECK(logged == 0, "no log, nothing logged");
    CHECK(byoc_clip_adjust(clip, 1, jaw, nanf(""), NULL, NULL) == BYOC_ERR_INVALID_ARGUMENT, "NaN value");
    CHECK(byoc_clip_adjust(clip, 7, jaw, 0.5f, NULL, NULL) == BYOC_ERR_INVALID_ARGUMENT, "frame out of range");
    OK(byoc_clip_apply_preference(clip));
    OK(byoc_clip_frame_values(clip, 1, values, outputs, NULL));
    CHECK(values[jaw] == 0.75f, "the adjusted value stays");
    OK(byoc_clip_diagram(clip, rows, 3));
    CHECK(rows[1].adjusted == 1 && rows[1].key == 1 && rows[0].adjusted == 0, "diagram");

    /* export, re-import, same values */
    snprintf(json, sizeof json, "%s/results.json", argv[4]);
    OK(byoc_clip_export_json(clip, json));
    OK(byoc_clip_import_json(json, &again));
    for (i = 0; i < frames; i++) {
        OK(byoc_clip_frame_values(clip, i, values, outputs, NULL));
        OK(byoc_clip_frame_values(again, i, values2, outputs, NULL));
        CHECK(memcmp(values, values2, outputs * sizeof *values) == 0, "re-imported values");
    }

    /* bind the adapter's names to differently spelled mesh names */
    for (i = 0; i < outputs; i++) {
        names[i] = adapter_name(adapter, i);
        mesh_names[i] = (char *)malloc(strlen(names[i]) + 16);
        if (!mesh_names[i]) return 2;
        sprintf(mesh_names[i], "Face.BS_%s", names[i]);
    }
    OK(byoc_binding_new((const char *const *)names, outputs, (const char *const *)mesh_names, outputs, 100.0f, 0.8f, &binding));
    OK(byoc_binding_counts(binding, &entries, &unmatched, NULL));
    CHECK(entries == outputs && unmatched == 0, "all names bound");
    OK(byoc_binding_apply(binding, values, outputs, weights, outputs));
    CHECK(fabsf(weights[jaw] - 100.0f * values[jaw]) < 1e-4f, "weights scaled to 0-100");

    /* misuse of live and freed handles */
    CHECK(byoc_clip_frame_count((const byoc_clip *)binding, &frames) == BYOC_ERR_BAD_HANDLE, "wrong handle kind");
    byoc_clip_free(again);
    byoc_clip_free(again); /* double free: ignored */
    CHECK(byoc_clip_frame_count(again, &frames) == BYOC_ERR_BAD_HANDLE, "freed handle");

    for (i = 0; i < outputs; i++) {
        free(names[i]);
        free(mesh_names[i]);
    }
    free(names);
    free(mesh_names);
    free(weights);
    free(values);
    free(values2);
    free(coefs);
    free(features);
    free(pixels);
    byoc_binding_free(binding);
    byoc_clip_free(clip);
    byoc_tracker_free(tracker);
    byoc_adapter_free(adapter);
    byoc_adapter_free(adapter);
    if (failures) {
        fprintf(stderr, "%d checks failed\n", failures);
        return 1;
    }
    printf("abi_smoke: all checks passed\n");
    return 0;
}
