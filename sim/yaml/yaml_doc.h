/*
 * yaml_doc.h - a YAML document as a small tree that remembers the line and
 * column of every node, built from libfyaml's event stream, and the typed
 * field readers that every loader of marie's files shares (worlds, robot
 * types, scenarios).
 *
 * Every reader reports "FILE:LINE:COL: message" into the error buffer of the
 * yaml_doc and returns -1; the loaders stop at the first error.
 *
 * The input gate: before libfyaml sees a byte, a file must be a regular file
 * (not a folder, FIFO, device or socket), at most yaml_max_input_bytes()
 * long, and UTF-8 text without NUL bytes or control characters other than
 * tab, line feed and carriage return; anything else is refused with the
 * line and column of the offending byte.
 */
#ifndef MARIE_YAML_DOC_H
#define MARIE_YAML_DOC_H

#include <stdbool.h>
#include <stddef.h>

typedef enum yaml_kind { YAML_SCALAR, YAML_SEQ, YAML_MAP } yaml_kind;

typedef struct yaml_node {
    yaml_kind kind;
    int line, col;    /* 1-based position of the node's first character */
    long size;        /* nodes in this subtree, counting what aliases repeat */
    char *text;       /* scalar: its text, NUL-terminated */
    bool plain;       /* scalar: unquoted (so "null", ".nan" keep their YAML meaning) */
    int n;            /* sequence items or mapping pairs */
    int cap;          /* room in item and key */
    struct yaml_node **item; /* sequence items; mapping values */
    struct yaml_node **key;  /* mapping keys (scalars) */
    const char *origin;      /* NULL: a node of the file; else what put it there (an
                                override, "--set PATH=VALUE"), named by messages
                                instead of FILE:LINE:COL */
} yaml_node;

typedef struct yaml_doc {
    const char *path;   /* file name used in messages */
    yaml_node *root;    /* NULL for an empty document */
    struct yaml_block *blocks; /* the memory of every node and text, freed together */
    char *err;          /* the caller's error buffer */
    size_t errlen;
} yaml_doc;

/* Default of the input size limit: 16 MiB. */
#define YAML_MAX_INPUT_DEFAULT ((size_t)16 << 20)

/*
 * Commas and opening brackets on one line, at most: libfyaml keeps every
 * token of a line of a flow list until the line ends (some 400 bytes each).
 */
#define YAML_MAX_LINE_ITEMS (1L << 18)

/* Brackets '[' and '{' open at once, at most (the tree nests 64 deep). */
#define YAML_MAX_OPEN_BRACKETS 64

/* Nodes that aliases may repeat in one document, in all. */
#define YAML_MAX_ALIASED_NODES (1L << 22)

/*
 * The input size limit in bytes: the environment variable
 * MARIE_MAX_INPUT_BYTES (a whole number of bytes, 1 or more) or
 * YAML_MAX_INPUT_DEFAULT. 0 with a message in err when the variable is
 * malformed.
 */
size_t yaml_max_input_bytes(char *err, size_t errlen);

/* Parses the file into doc. 0, or -1 with "FILE:LINE:COL: message" in err. */
int yaml_load_file(yaml_doc *doc, const char *path, char *err, size_t errlen);

/*
 * The same for text already in memory (len bytes, NUL not needed), through
 * the same gate; name is the file name of the messages and must outlive doc.
 */
int yaml_load_text(yaml_doc *doc, const char *name, const char *text, size_t len, char *err,
                   size_t errlen);
void yaml_doc_free(yaml_doc *doc);

/* Writes "FILE:LINE:COL: message" about node n (the file's 1:1 if NULL), or
   "ORIGIN: message" for a node an override put there; returns -1. */
int yaml_error(yaml_doc *doc, const yaml_node *n, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/*
 * Overrides: sets the node at a dotted path of the document (`seed`,
 * `robots.cart1.plant.wheelbase`; a whole number selects an item of a
 * sequence: `robots.cart1.script.0.at`) to value, YAML text parsed as a
 * document of its own (a number, a word, a flow list or mapping). Mappings
 * on the way that are absent are created, an empty document's root
 * included; the nodes created or replaced carry origin (which must outlive
 * doc) so that the loader's messages about them read "ORIGIN: message".
 * A path through a scalar, past the end of a sequence or with an empty
 * component is refused: -1 with "ORIGIN: message" in doc's error buffer.
 */
int yaml_set_path(yaml_doc *doc, const char *path, const char *value, const char *origin);

/* Value of key in mapping m, or NULL. */
yaml_node *yaml_get(const yaml_node *m, const char *key);

/* True for an empty value ("key:" alone, ~ or null): an optional list left empty. */
bool yaml_is_null(const yaml_node *n);

/*
 * Refuses any key of mapping m not in the NULL-terminated list; `what`
 * names the mapping in the message ("obstacle", "sensor 'front'").
 */
int yaml_check_keys(yaml_doc *doc, const yaml_node *m, const char *what,
                    const char *const *allowed);

/* Requires node n to be a mapping / sequence; `field` names it in the message. */
int yaml_expect_map(yaml_doc *doc, const yaml_node *n, const char *field);
int yaml_expect_seq(yaml_doc *doc, const yaml_node *n, const char *field);

/* Reads a finite number (refuses NaN, infinities and overflow such as 1e999). */
int yaml_number(yaml_doc *doc, const yaml_node *n, const char *field, double *out);
/* Reads an integer within [lo, hi]. */
int yaml_int(yaml_doc *doc, const yaml_node *n, const char *field, long lo, long hi,
             long *out);
/* Reads true/false. */
int yaml_bool(yaml_doc *doc, const yaml_node *n, const char *field, bool *out);
/* Reads a non-empty string shorter than len into out. */
int yaml_string(yaml_doc *doc, const yaml_node *n, const char *field, char *out,
                size_t len);

/*
 * Optional members of mapping m: if key is present, read it (checking the
 * range [lo, hi], inclusive unless open_lo/open_hi) into *out; if absent,
 * leave *out as it is. `scale` converts (degrees to radians: M_PI/180).
 */
int yaml_opt_number(yaml_doc *doc, const yaml_node *m, const char *key, double lo,
                    double hi, bool open_lo, double scale, double *out);
int yaml_opt_int(yaml_doc *doc, const yaml_node *m, const char *key, long lo, long hi,
                 int *out);

/* One scalar field of a struct, for table-driven mappings. */
typedef struct yaml_field {
    const char *key; /* NULL ends a table */
    size_t off;      /* offsetof the member */
    char type;       /* 'd' double, 'i' int */
    double lo, hi;   /* allowed range in file units, inclusive (lo exclusive if open_lo) */
    bool open_lo;
    double scale;    /* file units to SI (M_PI/180 for degrees); 1 otherwise */
} yaml_field;

/*
 * Reads every field of table f present in mapping m into the struct at base;
 * fields left out keep their value. Keys neither in f nor in extra (NULL-
 * terminated, may be NULL) are refused; `what` names the mapping.
 */
int yaml_read_fields(yaml_doc *doc, const yaml_node *m, const char *what,
                     const yaml_field *f, void *base, const char *const *extra);

/* Reads a sequence of exactly n finite numbers. */
int yaml_numbers(yaml_doc *doc, const yaml_node *n, const char *field, int count,
                 double *out);

/*
 * The same, number i within [lo[i], hi[i]] (arrays of count); names[i]
 * names it in messages ("x", "yaw"), or names is NULL ("element i").
 */
int yaml_numbers_within(yaml_doc *doc, const yaml_node *n, const char *field, int count,
                        const double *lo, const double *hi, const char *const *names,
                        double *out);

/*
 * A set of names, each with a value >= 0, for duplicate checks and look-ups
 * in constant time (keys of a large mapping, anchors, obstacle names).
 * Names are copied. Start from a zeroed set; free with yaml_names_free().
 */
typedef struct yaml_names {
    struct yaml_name_slot *slot;
    size_t cap, n;
} yaml_names;

/* Adds name with value when absent: -1 (added), else the value already held;
   -2 when out of memory. */
int yaml_names_add(yaml_names *s, const char *name, int value);
/* The value of name, or -1. */
int yaml_names_find(const yaml_names *s, const char *name);
/* Adds name or replaces its value: 0, or -2 when out of memory. */
int yaml_names_set(yaml_names *s, const char *name, int value);
void yaml_names_free(yaml_names *s);

#endif
