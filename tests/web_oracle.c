/* The reference decoder's answers for the JavaScript decoder's tests
 * (web/test/): plain C99 against the public C API only, so what the web
 * tests compare with is what an engine gets.
 *
 *   web_oracle status            reads file paths from stdin, one per line,
 *                                prints "<status number> <path>" for each
 *   web_oracle frames FILE OUT   writes every decoded frame to OUT
 *                                (binary32 LE, frame-major), prints "N M"
 *   web_oracle time FILE T OUT   writes the mesh at T seconds to OUT; prints
 *                                the status number of mpca_decoder_decode_time
 *   web_oracle triangles FILE OUT  writes the 3T vertex indices (uint32 LE)
 *                                  to OUT, prints "T"
 *   web_oracle bench FILE REPS   least-of-REPS time of decoding every frame
 *                                once, printed as nanoseconds per frame
 *
 * Exit 0 when the command ran (a file that fails to open is a result, not
 * an error, for "status"); 1 with a one-line message otherwise. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mpca/mpca.h"

static unsigned char* read_whole(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data;
  long length;
  if (!f) return NULL;
  if (fseek(f, 0, SEEK_END) != 0 || (length = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
    fclose(f);
    return NULL;
  }
  data = (unsigned char*)malloc(length > 0 ? (size_t)length : 1);
  if (data && fread(data, 1, (size_t)length, f) != (size_t)length) {
    free(data);
    data = NULL;
  }
  fclose(f);
  *size = (size_t)length;
  return data;
}

/* Opens PATH or prints why not; NULL on failure. */
static mpca_decoder* open_file(const char* path, mpca_info* info) {
  size_t size = 0;
  unsigned char* data = read_whole(path, &size);
  mpca_decoder* decoder = NULL;
  mpca_status status;
  if (!data) {
    fprintf(stderr, "web_oracle: cannot read %s\n", path);
    return NULL;
  }
  status = mpca_decoder_create(data, size, NULL, NULL, &decoder);
  free(data);
  if (status != MPCA_OK) {
    fprintf(stderr, "web_oracle: %s: %s\n", path, mpca_status_string(status));
    return NULL;
  }
  mpca_decoder_info(decoder, info);
  return decoder;
}

static int write_floats(const char* path, const float* values, size_t count) {
  FILE* f = fopen(path, "wb");
  int ok = f && fwrite(values, sizeof(float), count, f) == count;
  if (f && fclose(f) != 0) ok = 0;
  if (!ok) fprintf(stderr, "web_oracle: cannot write %s\n", path);
  return ok;
}

static int cmd_status(void) {
  char line[4096];
  while (fgets(line, sizeof line, stdin)) {
    size_t n = strlen(line), size = 0;
    unsigned char* data;
    mpca_decoder* decoder = NULL;
    mpca_status status;
    while (n && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
    if (!n) continue;
    data = read_whole(line, &size);
    if (!data) {
      fprintf(stderr, "web_oracle: cannot read %s\n", line);
      return 1;
    }
    status = mpca_decoder_create(data, size, NULL, NULL, &decoder);
    free(data);
    mpca_decoder_destroy(decoder);
    printf("%d %s\n", (int)status, line);
  }
  return 0;
}

static int cmd_frames(const char* path, const char* out) {
  mpca_info info;
  mpca_decoder* decoder = open_file(path, &info);
  size_t frame_floats, bytes;
  float* frames;
  int ok;
  if (!decoder) return 1;
  frame_floats = (size_t)info.vertex_count * 3;
  bytes = frame_floats * info.frame_count * sizeof(float);
  frames = (float*)malloc(bytes ? bytes : 1);
  ok = frames && mpca_decoder_decode_frames(decoder, 0, info.frame_count, frames, 12,
                                            frame_floats * sizeof(float), bytes) == MPCA_OK;
  if (!ok) fprintf(stderr, "web_oracle: %s: decode failed\n", path);
  ok = ok && write_floats(out, frames, frame_floats * info.frame_count);
  if (ok) printf("%u %u\n", info.vertex_count, info.frame_count);
  free(frames);
  mpca_decoder_destroy(decoder);
  return ok ? 0 : 1;
}

static int cmd_time(const char* path, const char* seconds, const char* out) {
  mpca_info info;
  mpca_decoder* decoder = open_file(path, &info);
  size_t floats;
  float* positions;
  mpca_status status;
  int ok;
  if (!decoder) return 1;
  floats = (size_t)info.vertex_count * 3;
  positions = (float*)malloc(floats ? floats * sizeof(float) : 1);
  status = mpca_decoder_decode_time(decoder, strtod(seconds, NULL), positions, 12,
                                    floats * sizeof(float));
  printf("%d\n", (int)status);
  ok = status == MPCA_OK;
  if (!ok) fprintf(stderr, "web_oracle: %s at %s s: %s\n", path, seconds, mpca_status_string(status));
  ok = ok && write_floats(out, positions, floats);
  free(positions);
  mpca_decoder_destroy(decoder);
  return ok ? 0 : 1;
}

static int cmd_triangles(const char* path, const char* out) {
  mpca_info info;
  mpca_decoder* decoder = open_file(path, &info);
  size_t count;
  uint32_t* indices;
  FILE* f;
  int ok;
  if (!decoder) return 1;
  count = (size_t)info.triangle_count * 3;
  indices = (uint32_t*)malloc(count ? count * sizeof(uint32_t) : 1);
  ok = indices && mpca_decoder_triangles(decoder, indices, count) == MPCA_OK;
  f = ok ? fopen(out, "wb") : NULL;
  ok = f && fwrite(indices, sizeof(uint32_t), count, f) == count;
  if (f && fclose(f) != 0) ok = 0;
  if (!ok) fprintf(stderr, "web_oracle: %s: triangles not written\n", path);
  else printf("%u\n", info.triangle_count);
  free(indices);
  mpca_decoder_destroy(decoder);
  return ok ? 0 : 1;
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmd_bench(const char* path, const char* reps_text) {
  mpca_info info;
  mpca_decoder* decoder = open_file(path, &info);
  long reps = strtol(reps_text, NULL, 10);
  size_t floats;
  float* positions;
  double best = -1.0;
  long r;
  if (!decoder) return 1;
  floats = (size_t)info.vertex_count * 3;
  positions = (float*)malloc(floats ? floats * sizeof(float) : 1);
  for (r = 0; r < (reps > 0 ? reps : 1); ++r) {
    double start = now_seconds(), elapsed;
    uint32_t k;
    for (k = 0; k < info.frame_count; ++k)
      mpca_decoder_decode_frame(decoder, k, positions, 12, floats * sizeof(float));
    elapsed = now_seconds() - start;
    if (best < 0 || elapsed < best) best = elapsed;
  }
  printf("%.1f\n", 1e9 * best / (info.frame_count ? info.frame_count : 1));
  free(positions);
  mpca_decoder_destroy(decoder);
  return 0;
}

int main(int argc, char** argv) {
  const char* usage =
      "usage: web_oracle status | frames FILE OUT | time FILE SECONDS OUT | triangles FILE OUT | bench FILE REPS\n";
  if (argc == 2 && strcmp(argv[1], "status") == 0) return cmd_status();
  if (argc == 4 && strcmp(argv[1], "frames") == 0) return cmd_frames(argv[2], argv[3]);
  if (argc == 5 && strcmp(argv[1], "time") == 0) return cmd_time(argv[2], argv[3], argv[4]);
  if (argc == 4 && strcmp(argv[1], "bench") == 0) return cmd_bench(argv[2], argv[3]);
  if (argc == 4 && strcmp(argv[1], "triangles") == 0) return cmd_triangles(argv[2], argv[3]);
  fputs(usage, stderr);
  return 1;
}
