/*
 * _humpdyn.c - the C part of the Python package humpdyn: one call into the binding core
 * (bindings/core/hd_bind.h) per command, with the interpreter lock released while the
 * library integrates.
 *
 *   _humpdyn.run(command, options) -> (columns, scalars, warning, nrows)
 *
 * command is a str, options a sequence of (key, value) pairs of str, passed to
 * hd_bind_run in order. columns is a dict, CLI column name -> numpy float64 array of
 * nrows values (NaN where the CLI writes an empty field) or list of nrows str; scalars a
 * dict, CLI key -> float or str; warning the warning lines the CLI would print (str) or
 * None. A failed run raises InputError (HD_BIND_BADINPUT) or RunError (anything else),
 * both subclasses of Error, with the core's one-line message, its code in .code and the
 * run's warning lines (str or None) in .warning.
 *
 * The Python-facing API (keyword arguments, types, documentation) is humpdyn/__init__.py.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <string.h>

#include "hd_bind.h"
#include "humpdyn/humpdyn.h"

/* Length of the error buffer handed to the core (the CLI's messages are shorter). */
#define ERRLEN 8192

static PyObject *Error, *InputError, *RunError;

static PyObject *text_object(const char *s) {
  return PyUnicode_DecodeUTF8(s ? s : "", s ? (Py_ssize_t)strlen(s) : 0, "replace");
}

/* Raise @p cls with message @p msg, its .code and .warning (the warning lines of the
 * failed run, str, or None) attributes. */
static void raise_error(PyObject *cls, const char *msg, int code, const char *warning) {
  PyObject *text = text_object(msg);
  PyObject *exc = text ? PyObject_CallOneArg(cls, text) : NULL;
  PyObject *c = PyLong_FromLong(code);
  PyObject *w = warning ? text_object(warning) : Py_NewRef(Py_None);
  Py_XDECREF(text);
  if (exc && c && w && PyObject_SetAttrString(exc, "code", c) == 0 &&
      PyObject_SetAttrString(exc, "warning", w) == 0)
    PyErr_SetObject(cls, exc);
  Py_XDECREF(exc);
  Py_XDECREF(c);
  Py_XDECREF(w);
}

/* A str item of an option pair, copied (the copy outlives the lock release). */
static char *copy_text(PyObject *o, const char *what, Py_ssize_t index) {
  Py_ssize_t len;
  const char *s;
  char *copy;
  if (!PyUnicode_Check(o)) {
    PyErr_Format(PyExc_TypeError, "option %zd: the %s must be a str, not %.100s", index, what,
                 Py_TYPE(o)->tp_name);
    return NULL;
  }
  s = PyUnicode_AsUTF8AndSize(o, &len);
  if (!s)
    return NULL;
  if ((size_t)len != strlen(s)) {
    raise_error(InputError, "a key or value contains a NUL character", HD_BIND_BADINPUT, NULL);
    return NULL;
  }
  copy = PyMem_Malloc((size_t)len + 1);
  if (!copy) {
    PyErr_NoMemory();
    return NULL;
  }
  memcpy(copy, s, (size_t)len + 1);
  return copy;
}

static PyObject *number_column(const double *v, size_t n) {
  npy_intp dims[1] = {(npy_intp)n};
  PyObject *a = PyArray_SimpleNew(1, dims, NPY_FLOAT64);
  if (a && n)
    memcpy(PyArray_DATA((PyArrayObject *)a), v, n * sizeof *v);
  return a;
}

static PyObject *text_column(char *const *v, size_t n) {
  PyObject *list = PyList_New((Py_ssize_t)n);
  for (size_t i = 0; list && i < n; i++) {
    PyObject *s = text_object(v[i]);
    if (!s) {
      Py_CLEAR(list);
      break;
    }
    PyList_SET_ITEM(list, (Py_ssize_t)i, s);
  }
  return list;
}

/* The result as (columns, scalars, warning, nrows); NULL with an exception set. */
static PyObject *convert(const hd_bind_result *r) {
  PyObject *cols = NULL, *scalars = NULL, *warning = NULL, *out = NULL;
  if (r->nrows > (size_t)PY_SSIZE_T_MAX / sizeof(double))
    return PyErr_NoMemory();
  cols = PyDict_New();
  scalars = PyDict_New();
  if (!cols || !scalars)
    goto done;
  for (size_t j = 0; j < r->ncols; j++) {
    const hd_bind_column *c = &r->cols[j];
    PyObject *v;
    if (c->num)
      v = number_column(c->num, r->nrows);
    else if (c->text)
      v = text_column(c->text, r->nrows);
    else {
      PyErr_Format(RunError, "column %zu (%s) holds neither numbers nor text", j,
                   c->name ? c->name : "?");
      goto done;
    }
    if (!v || PyDict_SetItemString(cols, c->name ? c->name : "", v) < 0) {
      Py_XDECREF(v);
      goto done;
    }
    Py_DECREF(v);
  }
  for (size_t j = 0; j < r->nscalars; j++) {
    const hd_bind_scalar *s = &r->scalars[j];
    PyObject *v = s->text ? text_object(s->text) : PyFloat_FromDouble(s->num);
    if (!v || PyDict_SetItemString(scalars, s->name ? s->name : "", v) < 0) {
      Py_XDECREF(v);
      goto done;
    }
    Py_DECREF(v);
  }
  if (r->warning) {
    warning = text_object(r->warning);
    if (!warning)
      goto done;
  } else {
    warning = Py_NewRef(Py_None);
  }
  out = Py_BuildValue("(OOOn)", cols, scalars, warning, (Py_ssize_t)r->nrows);
done:
  Py_XDECREF(cols);
  Py_XDECREF(scalars);
  Py_XDECREF(warning);
  return out;
}

static void free_kv(hd_bind_kv *kv, Py_ssize_t n) {
  for (Py_ssize_t i = 0; kv && i < n; i++) {
    PyMem_Free((void *)kv[i].key);
    PyMem_Free((void *)kv[i].value);
  }
  PyMem_Free(kv);
}

PyDoc_STRVAR(run_doc, "run(command, options) -> (columns, scalars, warning, nrows)\n\n"
                      "Run one humpdyn command in process. options: a sequence of (key, value)\n"
                      "pairs of str, as hd_bind_run takes them. Use the functions of the\n"
                      "humpdyn package rather than this one.");

static PyObject *py_run(PyObject *self, PyObject *args) {
  PyObject *command, *options, *seq = NULL, *out = NULL;
  hd_bind_kv *kv = NULL;
  char *cmd = NULL;
  Py_ssize_t n = 0;
  hd_bind_result res;
  PyThreadState *ts;
  char *err = NULL;
  int rc;
  (void)self;
  hd_bind_result_init(&res);
  if (!PyArg_ParseTuple(args, "UO:run", &command, &options))
    return NULL;
  cmd = copy_text(command, "command", 0);
  if (!cmd)
    return NULL;
  seq = PySequence_Fast(options, "options must be a sequence of (key, value) pairs");
  if (!seq)
    goto done;
  n = PySequence_Fast_GET_SIZE(seq);
  kv = PyMem_Calloc(n > 0 ? (size_t)n : 1, sizeof *kv);
  err = PyMem_Malloc(ERRLEN);
  if (!kv || !err) {
    PyErr_NoMemory();
    goto done;
  }
  for (Py_ssize_t i = 0; i < n; i++) { /* kv is zeroed: free_kv frees what was copied */
    PyObject *pair = PySequence_Fast_GET_ITEM(seq, i);
    if (!PyTuple_Check(pair) || PyTuple_GET_SIZE(pair) != 2) {
      PyErr_Format(PyExc_TypeError, "option %zd: expected a (key, value) tuple, not %.100s", i,
                   Py_TYPE(pair)->tp_name);
      goto done;
    }
    kv[i].key = copy_text(PyTuple_GET_ITEM(pair, 0), "key", i);
    if (!kv[i].key)
      goto done;
    kv[i].value = copy_text(PyTuple_GET_ITEM(pair, 1), "value", i);
    if (!kv[i].value)
      goto done;
  }
  err[0] = '\0';
  /* the lock released around the run (what Py_BEGIN/END_ALLOW_THREADS expand to) */
  ts = PyEval_SaveThread();
  rc = hd_bind_run(cmd, kv, (size_t)n, &res, err, ERRLEN);
  PyEval_RestoreThread(ts);
  if (rc == HD_BIND_OK)
    out = convert(&res);
  else
    raise_error(rc == HD_BIND_BADINPUT ? InputError : RunError,
                err[0] ? err : "the run failed without a message", rc, res.warning);
done:
  hd_bind_result_free(&res);
  free_kv(kv, kv ? n : 0);
  PyMem_Free(err);
  PyMem_Free(cmd);
  Py_XDECREF(seq);
  return out;
}

PyDoc_STRVAR(version_doc, "version() -> str: the library's version (hd_version()).");

static PyObject *py_version(PyObject *self, PyObject *unused) {
  (void)self;
  (void)unused;
  return PyUnicode_FromString(hd_version());
}

PyDoc_STRVAR(commands_doc, "commands() -> tuple of str: the commands run() accepts.");

static PyObject *py_commands(PyObject *self, PyObject *unused) {
  const char *const *c = hd_bind_commands();
  Py_ssize_t n = 0;
  PyObject *t;
  (void)self;
  (void)unused;
  while (c && c[n])
    n++;
  t = PyTuple_New(n);
  for (Py_ssize_t i = 0; t && i < n; i++) {
    PyObject *s = PyUnicode_FromString(c[i]);
    if (!s) {
      Py_CLEAR(t);
      break;
    }
    PyTuple_SET_ITEM(t, i, s);
  }
  return t;
}

static PyMethodDef methods[] = {
    {"run", py_run, METH_VARARGS, run_doc},
    {"version", py_version, METH_NOARGS, version_doc},
    {"commands", py_commands, METH_NOARGS, commands_doc},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    "humpdyn._humpdyn",
    "The C part of humpdyn: runs one command of the library in process.",
    -1,
    methods,
    NULL,
    NULL,
    NULL,
    NULL,
};

PyDoc_STRVAR(error_doc, "A humpdyn command failed; str(e) is the library's one-line message (the "
                        "CLI's, without 'humpdyn: error: '), e.code its exit status.");
PyDoc_STRVAR(input_doc, "Bad command, option or value (the CLI's exit status 2); also a "
                        "ValueError.");
PyDoc_STRVAR(runerr_doc, "The run itself failed (the CLI's exit status 1); also a RuntimeError.");

static PyObject *new_error(const char *name, const char *doc, PyObject *base1, PyObject *base2) {
  PyObject *bases = base2 ? PyTuple_Pack(2, base1, base2) : PyTuple_Pack(1, base1);
  PyObject *cls;
  if (!bases)
    return NULL;
  cls = PyErr_NewExceptionWithDoc(name, doc, bases, NULL);
  Py_DECREF(bases);
  return cls;
}

PyMODINIT_FUNC PyInit__humpdyn(void) {
  PyObject *m;
  import_array();
  m = PyModule_Create(&module);
  if (!m)
    return NULL;
  Error = new_error("humpdyn.Error", error_doc, PyExc_Exception, NULL);
  InputError = Error ? new_error("humpdyn.InputError", input_doc, Error, PyExc_ValueError) : NULL;
  RunError =
      InputError ? new_error("humpdyn.RunError", runerr_doc, Error, PyExc_RuntimeError) : NULL;
  if (!RunError || PyModule_AddObjectRef(m, "Error", Error) < 0 ||
      PyModule_AddObjectRef(m, "InputError", InputError) < 0 ||
      PyModule_AddObjectRef(m, "RunError", RunError) < 0 ||
      PyModule_AddIntConstant(m, "OK", HD_BIND_OK) < 0 ||
      PyModule_AddIntConstant(m, "FAILED", HD_BIND_FAILED) < 0 ||
      PyModule_AddIntConstant(m, "BADINPUT", HD_BIND_BADINPUT) < 0) {
    Py_DECREF(m);
    return NULL;
  }
  return m;
}
