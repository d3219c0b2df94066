/*
 * yaml_priv.h - the input gate of the YAML reader (yaml_input.c), shared
 * with the parser (yaml_doc.c).
 */
#ifndef MARIE_YAML_PRIV_H
#define MARIE_YAML_PRIV_H

#include <stddef.h>

/*
 * Reads the file at path into a malloc'd buffer (*len bytes, one more
 * allocated and set to NUL): a regular file of at most limit bytes. 0, or
 * -1 with "PATH:1:1: message" in err.
 */
int yaml_read_input(const char *path, size_t limit, char **text, size_t *len, char *err,
                    size_t errlen);

/*
 * Checks that text is UTF-8 without NUL bytes, byte-order marks of UTF-16
 * or UTF-32, or control characters other than tab, line feed and carriage
 * return. 0, or -1 with "NAME:LINE:COL: message" in err, the position
 * counted as libfyaml counts it (lines end at LF, CR LF or a lone CR;
 * columns are characters, from 1).
 */
int yaml_check_text(const char *name, const char *text, size_t len, char *err, size_t errlen);

/* Line and column (from 1) of byte offset pos of text, counted as above. */
void yaml_text_position(const char *text, size_t len, size_t pos, int *line, int *col);

/* Memory from the document's blocks, freed with it (yaml_set.c grows the
   tree with it); NULL when out of memory. */
struct yaml_doc;
void *yaml_alloc(struct yaml_doc *doc, size_t size);

/* Moves the memory of from (its nodes stay where they are) into doc, which
   frees it; from is left empty. */
void yaml_adopt(struct yaml_doc *doc, struct yaml_doc *from);

#endif
