#ifndef ISPH_FONT5X7_H
#define ISPH_FONT5X7_H
/* A tiny built-in 5x7 bitmap font (printable ASCII) for captions and colour-bar labels
 * drawn into RGB images, so frames need no font files on a cluster node. */
#include <stddef.h>

#define FONT5X7_ADVANCE 6 /* pixels per character at scale 1 (5 + 1 gap) */
#define FONT5X7_HEIGHT 7

/* Draw text into a top-down RGB image (w x h, 3 bytes per pixel) with its top-left corner
 * at (x, y), each font pixel a scale x scale block; clipped at the image edges.
 * Characters outside 32..126 are drawn as '?'. */
void font5x7_draw(unsigned char *rgb, int w, int h, int x, int y, const char *text, int scale,
                  const unsigned char color[3]);
/* Width in pixels of text at scale. */
int font5x7_width(const char *text, int scale);

#endif
