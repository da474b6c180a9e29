/* Plays an mpca file the way a game does: 60 updates a second for the
 * clip's duration, each at a fractional time, decoding straight into a
 * vertex buffer of interleaved positions and normals.
 *
 *   playback FILE.mpca [--quiet]
 *
 * Prints each update's time and decode cost, then a summary. Plain C99
 * against the installed decoder: mpca.h and -lmpca_decoder. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mpca/mpca.h"

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The whole file in memory, or NULL with a message. */
static unsigned char* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  unsigned char* data = NULL;
  long length;
  if (!f) {
    fprintf(stderr, "playback: cannot open %s\n", path);
    return NULL;
  }
  if (fseek(f, 0, SEEK_END) != 0 || (length = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
    fprintf(stderr, "playback: cannot size %s\n", path);
    fclose(f);
    return NULL;
  }
  data = (unsigned char*)malloc(length > 0 ? (size_t)length : 1);
  if (data && fread(data, 1, (size_t)length, f) != (size_t)length) {
    free(data);
    data = NULL;
    fprintf(stderr, "playback: cannot read %s\n", path);
  }
  fclose(f);
  *size = (size_t)length;
  return data;
}

int main(int argc, char** argv) {
  const int quiet = argc > 2 && strcmp(argv[2], "--quiet") == 0;
  const double update_rate = 60.0;
  size_t size = 0, buffer_bytes;
  unsigned char* data;
  mpca_decoder* decoder = NULL;
  mpca_info info;
  mpca_status status;
  float* vertices;
  double duration, worst = 0, total = 0;
  unsigned long updates = 0, u;

  if (argc < 2 || strcmp(argv[1], "--help") == 0) {
    fprintf(argc < 2 ? stderr : stdout, "usage: playback FILE.mpca [--quiet]\n");
    return argc < 2 ? 2 : 0;
  }
  data = read_file(argv[1], &size);
  if (!data) return 1;
  status = mpca_decoder_create(data, size, NULL, NULL, &decoder);
  free(data); /* the decoder keeps no reference to the file */
  if (status != MPCA_OK) {
    fprintf(stderr, "playback: %s: %s\n", argv[1], mpca_status_string(status));
    return 1;
  }
  mpca_decoder_info(decoder, &info);
  duration = (info.frame_count - 1) / (double)info.frames_per_second;
  buffer_bytes = (size_t)info.vertex_count * 6 * sizeof(float);
  vertices = (float*)malloc(buffer_bytes);
  if (!vertices) {
    fprintf(stderr, "playback: out of memory\n");
    mpca_decoder_destroy(decoder);
    return 1;
  }
  printf("%s: %u vertices, %u triangles, %u frames at %g fps (%.3f s), %u parts\n", argv[1],
         info.vertex_count, info.triangle_count, info.frame_count, info.frames_per_second,
         duration, info.part_count);

  for (u = 0; u / update_rate <= duration; ++u) {
    const double t = u / update_rate, start = now_seconds();
    status = mpca_decoder_decode_time(decoder, t, vertices, 24, buffer_bytes);
    if (status == MPCA_OK)
      status = mpca_decoder_normals(decoder, vertices, 24, buffer_bytes, vertices + 3, 24,
                                    buffer_bytes - 12);
    if (status != MPCA_OK) {
      fprintf(stderr, "playback: t = %.4f s: %s\n", t, mpca_status_string(status));
      break;
    }
    {
      const double cost = now_seconds() - start;
      total += cost;
      if (cost > worst) worst = cost;
      if (!quiet) printf("t %.4f s  decode %.1f us\n", t, 1e6 * cost);
    }
    ++updates;
  }
  if (status == MPCA_OK)
    printf("played %lu updates: mean %.1f us, worst %.1f us per update (positions + normals)\n",
           updates, updates ? 1e6 * total / updates : 0.0, 1e6 * worst);
  free(vertices);
  mpca_decoder_destroy(decoder);
  return status == MPCA_OK ? 0 : 1;
}
