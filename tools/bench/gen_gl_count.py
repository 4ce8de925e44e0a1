#!/usr/bin/env python3
"""Generate src/core/gl_count_gen.{h,c}: one counting wrapper per OpenGL ES
function (ES 3.0 core, ES 1.1 core, and the ES 1.1 extension functions the
library fetches through eglGetProcAddress), and the macros that send every GL
name the library uses to its wrapper (object-like macros, so calls and taken
function pointers both go through them).

Run from the repository root when the library starts fetching another GL
function with eglGetProcAddress (add it to EXT_FUNCS) or the GL headers grow:
    python3 tools/bench/gen_gl_count.py [OUTPUT_DIR (default src/core)]
The output is checked in so that building needs neither Python nor these
exact system headers."""
import re
import sys

GL3 = "/usr/include/GLES3/gl3.h"
GL1 = "/usr/include/GLES/gl.h"
GL1EXT = "/usr/include/GLES/glext.h"
GL2EXT = "/usr/include/GLES2/gl2ext.h"
# Fetched with eglGetProcAddress by src/ (test_gl_count checks none is missed).
EXT_FUNCS = ["glBindFramebufferOES", "glBindRenderbufferOES", "glCheckFramebufferStatusOES",
             "glDeleteFramebuffersOES", "glDeleteRenderbuffersOES", "glFramebufferRenderbufferOES",
             "glFramebufferTexture2DOES", "glGenFramebuffersOES", "glGenRenderbuffersOES",
             "glGenerateMipmapOES", "glRenderbufferStorageOES", "glTexGeniOES",
             "glGetGraphicsResetStatusEXT", "glGetGraphicsResetStatusKHR"]

PROTO = re.compile(r"^GL_API(?:CALL)?\s+(.+?)\s*GL_APIENTRY\s+(gl\w+)\s*\((.*)\);", re.M)


def parse(path):
    out = {}
    for ret, name, params in PROTO.findall(open(path).read()):
        params = params.strip()
        plist = [] if params in ("", "void") else [p.strip() for p in params.split(",")]
        names = []
        for p in plist:
            m = re.search(r"(\w+)\s*(\[\d*\])?$", p)
            names.append(m.group(1))
        out[name] = (ret.strip(), plist, names)
    return out


def kind(name):
    """The kind a call counts under (dg_gl_call_kind)."""
    n = name[2:]
    if re.match(r"(Uniform|ProgramUniform)", n) and not n.startswith("UniformBlockBinding"):
        return "UNIFORM"
    if re.match(r"(Draw(Arrays|Elements|RangeElements|Tex)|Clear$|BlitFramebuffer)", n):
        return "DRAW"
    if re.match(r"(Get|Is[A-Z]|CheckFramebufferStatus|ReadPixels|ClientWaitSync|TestFence)", n):
        return "QUERY"
    if re.match(r"(TexImage|TexSubImage|CompressedTex|CopyTex|TexStorage|BufferData|BufferSubData|"
                r"GenerateMipmap|MapBuffer|UnmapBuffer|FlushMappedBufferRange)", n):
        return "UPLOAD"
    if re.match(r"(VertexAttrib|EnableVertexAttribArray|DisableVertexAttribArray|BindVertexArray|"
                r"(Vertex|Normal|Color|TexCoord|PointSize)Pointer|(Enable|Disable)ClientState|"
                r"ClientActiveTexture)", n):
        return "VERTEX"
    if re.match(r"(Gen|Delete|Create|ShaderSource|CompileShader|LinkProgram|AttachShader|DetachShader|"
                r"BindAttribLocation|ValidateProgram|Flush|Finish|ReleaseShaderCompiler|ShaderBinary|"
                r"ProgramBinary|ProgramParameter|RenderbufferStorage|FenceSync|WaitSync|"
                r"TransformFeedbackVaryings|UniformBlockBinding|InvalidateFramebuffer|"
                r"InvalidateSubFramebuffer)", n):
        return "OTHER"
    return "STATE"


# Hand-written trackers in src/core/gl_count.c (they know what state a call
# sets and return whether it was set already).
TRACKED = {"glUseProgram", "glActiveTexture", "glClientActiveTexture", "glBindTexture", "glBindBuffer",
           "glBindFramebuffer", "glBindFramebufferOES", "glBindRenderbuffer", "glBindRenderbufferOES",
           "glBindVertexArray", "glEnable", "glDisable", "glEnableClientState", "glDisableClientState",
           "glEnableVertexAttribArray", "glDisableVertexAttribArray", "glVertexAttribPointer",
           "glVertexAttribDivisor", "glVertexPointer", "glNormalPointer", "glColorPointer",
           "glTexCoordPointer", "glTexEnvi", "glTexEnvf", "glTexEnvfv", "glTexParameteri", "glTexParameterf",
           "glLightfv", "glLightf", "glMaterialfv", "glMaterialf", "glFogfv", "glLightModelfv",
           "glLoadMatrixf", "glLoadIdentity", "glMultMatrixf", "glTranslatef", "glRotatef", "glScalef",
           "glOrthof", "glFrustumf", "glPopMatrix"}
# Setters whose whole argument list is the state they set (first argument
# included as a key where it names which state: glHint's target, ...).
SIMPLE = {"glViewport", "glScissor", "glBlendFunc", "glBlendFuncSeparate", "glBlendEquation",
          "glBlendEquationSeparate", "glBlendColor", "glDepthFunc", "glDepthMask", "glDepthRangef",
          "glColorMask", "glCullFace", "glFrontFace", "glStencilFunc", "glStencilOp", "glStencilMask",
          "glPolygonOffset", "glClearColor", "glClearDepthf", "glClearStencil", "glLineWidth",
          "glAlphaFunc", "glColor4f", "glColor4ub", "glShadeModel", "glPointSize", "glMatrixMode",
          "glSampleCoverage", "glLogicOp", "glNormal3f", "glReadBuffer"}
KEYED = {"glHint", "glPixelStorei", "glFogf", "glFogx", "glLightModelf", "glStencilFuncSeparate",
         "glStencilOpSeparate", "glStencilMaskSeparate", "glTexGeniOES"}
# Anything that may change bindings or uniforms behind the shadow state.
INVALIDATE = re.compile(r"^gl(Delete\w+|LinkProgram|ProgramBinary)$")

UNIFORM_SCALAR = re.compile(r"^glUniform([1-4])(f|i|ui)$")
UNIFORM_VECTOR = re.compile(r"^glUniform([1-4])(f|i|ui)v$")
UNIFORM_MATRIX = re.compile(r"^glUniformMatrix([2-4])(?:x([2-4]))?fv$")


def track_code(name, params, names):
    """(statements, expression): the expression is true when the call sets
    state that is set already."""
    def mix(args):
        return "".join(" h = dgi_glc_mix(h, &%s, sizeof %s);" % (a, a) for a in args)
    if name in TRACKED:
        return "", "dgi_glc_track_%s(%s)" % (name, ", ".join(names))
    if name in SIMPLE or name in KEYED:
        sub = "(uint32_t)%s" % names[0] if name in KEYED else "0"
        return ("uint64_t h = DGI_GLC_H0;" + mix(names),
                "dgi_glc_set(dgi_glc_key(DGI_GLC_F_%s, %s), h)" % (name, sub))
    m = UNIFORM_SCALAR.match(name)
    if m:
        return "uint64_t h = DGI_GLC_H0;" + mix(names[1:]), "dgi_glc_uniform(%s, h)" % names[0]
    m = UNIFORM_VECTOR.match(name)
    if m:
        return "", "dgi_glc_uniform(%s, dgi_glc_mix(DGI_GLC_H0, %s, (size_t)(%s > 0 ? %s : 0) * %s * 4))" % (
            names[0], names[2], names[1], names[1], m.group(1))
    m = UNIFORM_MATRIX.match(name)
    if m:
        cols, rows = int(m.group(1)), int(m.group(2) or m.group(1))
        return "", ("dgi_glc_uniform(%s, dgi_glc_mix(dgi_glc_mix(DGI_GLC_H0, &%s, sizeof %s), %s, "
                    "(size_t)(%s > 0 ? %s : 0) * %d * 4))") % (
            names[0], names[2], names[2], names[3], names[1], names[1], cols * rows)
    if INVALIDATE.match(name):
        return "dgi_glc_invalidate();", "DGI_GLC_NEEDED"
    return "", "DGI_GLC_NEEDED"


def main():
    gl3 = parse(GL3)
    gl1 = parse(GL1)
    ext = parse(GL1EXT)
    ext2 = parse(GL2EXT)
    funcs = []  # (name, ret, params, names, fixed_only, ext)
    for n, (r, p, a) in sorted(gl3.items()):
        funcs.append((n, r, p, a, False, False))
    for n, (r, p, a) in sorted(gl1.items()):
        if n not in gl3:
            funcs.append((n, r, p, a, True, False))
    for n in EXT_FUNCS:  # ES 1.1 extensions need the fixed backend's headers
        r, p, a = ext[n] if n in ext else ext2[n]
        funcs.append((n, r, p, a, n in ext, True))

    h = ["/* Generated by tools/bench/gen_gl_count.py from the OpenGL ES headers: do not edit. */",
         "#ifndef DMGL_GL_COUNT_GEN_H", "#define DMGL_GL_COUNT_GEN_H", "", "enum dgi_glc_function {"]
    for f in funcs:
        h.append("    DGI_GLC_F_%s," % f[0])
    h += ["    DGI_GLC_F_COUNT", "};", ""]
    h.append("#if defined(DMGL_GL_COUNT) && !defined(DGI_GLC_NO_REMAP)")
    for name, ret, params, names, fixed, is_ext in funcs:
        if is_ext:
            continue
        guard = fixed
        if guard:
            h.append("#if defined(DMGL_HAVE_FIXED)")
        h.append("%s dgi_glc_%s(%s);" % (ret, name, ", ".join(params) or "void"))
        h.append("#define %s dgi_glc_%s" % (name, name))
        if guard:
            h.append("#endif")
    h += ["/* EGL: extension functions come back wrapped; a context switch resets the shadow state */",
          "__eglMustCastToProperFunctionPointerType dgi_glc_eglGetProcAddress(const char *procname);",
          "#define eglGetProcAddress dgi_glc_eglGetProcAddress",
          "EGLBoolean dgi_glc_eglMakeCurrent(EGLDisplay dpy, EGLSurface draw, EGLSurface read, EGLContext ctx);",
          "#define eglMakeCurrent dgi_glc_eglMakeCurrent"]
    h += ["#endif", "#endif", ""]

    c = ["/* Generated by tools/bench/gen_gl_count.py from the OpenGL ES headers: do not edit.",
         " * One wrapper per GL function: count it (and whether it set state already",
         " * set) when counting is on, then call the driver. */",
         "#define DGI_GLC_NO_REMAP 1", "#include \"core/gl_count.h\"", "", "#if defined(DMGL_GL_COUNT)", ""]
    c.append("const dgi_glc_info dgi_glc_functions[DGI_GLC_F_COUNT] = {")
    for f in funcs:
        c.append("    {\"%s\", DG_GL_CALL_%s}," % (f[0], kind(f[0])))
    c += ["};", ""]
    for name, ret, params, names, fixed, is_ext in funcs:
        if fixed:
            c.append("#if defined(DMGL_HAVE_FIXED)")
        args = ", ".join(names)
        if is_ext:
            c.append("static %s(GL_APIENTRY *real_%s)(%s);" % (ret, name, ", ".join(params) or "void"))
        c.append("%s dgi_glc_%s(%s) {" % (ret, name, ", ".join(params) or "void"))
        pre, expr = track_code(name, params, names)
        if pre:
            c.append("    if (dgi_glc_on) {")
            c.append("        " + pre)
            c.append("        dgi_glc_tick(DGI_GLC_F_%s, %s);" % (name, expr))
            c.append("    }")
        else:
            c.append("    if (dgi_glc_on) dgi_glc_tick(DGI_GLC_F_%s, %s);" % (name, expr))
        callee = "real_%s" % name if is_ext else name
        if ret == "void":
            c.append("    %s(%s);" % (callee, args))
        else:
            c.append("    return %s(%s);" % (callee, args))
        c.append("}")
        if fixed:
            c.append("#endif")
    # eglGetProcAddress: the extension wrappers in place of the driver's entry points
    c += ["", "dgi_glc_proc dgi_glc_ext_wrapper(const char *name, dgi_glc_proc real) {", "    (void)name;", "    (void)real;"]
    for name, ret, params, names, fixed, is_ext in funcs:
        if not is_ext:
            continue
        if fixed:
            c.append("#if defined(DMGL_HAVE_FIXED)")
        c.append("    if (!strcmp(name, \"%s\")) {" % name)
        c.append("        if (!real) return NULL;")
        c.append("        real_%s = (%s(GL_APIENTRY *)(%s))real;" % (name, ret, ", ".join(params) or "void"))
        c.append("        return (dgi_glc_proc)dgi_glc_%s;" % name)
        c.append("    }")
        if fixed:
            c.append("#endif")
    c += ["    return NULL;", "}", "", "#endif", ""]
    out = sys.argv[1] if len(sys.argv) > 1 else "src/core"
    open(out + "/gl_count_gen.h", "w").write("\n".join(h))
    open(out + "/gl_count_gen.c", "w").write("\n".join(c))
    print("%d GL functions wrapped" % len(funcs), file=sys.stderr)


if __name__ == "__main__":
    main()
