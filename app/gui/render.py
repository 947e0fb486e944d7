"""OpenGL skeleton rendering into offscreen textures (shown with ``imgui.image``).

Everything here runs on the GUI thread with the window's GL 3.3+ core context current.

- :class:`SkeletonRenderer` owns the shaders and meshes: bones are instanced cylinders
  (one draw call per skeleton: an instance buffer of bone start/end/colour rows), joints
  instanced spheres, the ground a line grid; Lambert lighting with two lights.
- :class:`RenderTarget` is a multisampled framebuffer resolved into a texture.
- :class:`ThumbnailCache` renders a 12-joint body once per (key) into its own texture and
  keeps the most recently used ones (candidate thumbnails are never re-rendered per frame).

The renderer takes arrays only -- bone segments (B, 2, 3), their colours (B, 3), joint
points (N, 3), a camera direction (3,) -- and knows nothing of bodies, sides or views
(``palette`` colours the bones, the candidate panel turns a view number into a direction).
A thumbnail is orthographic, looking from ``D`` at the body with ``right = up × D`` and
``up = +Y``, so it looks like the sketch it matched.
"""
from __future__ import annotations

import ctypes
from collections import OrderedDict
from typing import Hashable

import numpy as np
from OpenGL import GL

_MESH_VS = """
#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec3 i_a;
layout(location = 3) in vec3 i_b;
layout(location = 4) in vec3 i_color;
layout(location = 5) in float a_ball;  // bone-and-ball mesh: 1 on the ball's vertices
uniform mat4 u_vp;
uniform float u_radius;
uniform int u_sphere;  // 0: cylinders, 1: spheres, 2: cylinders with a ball at their end
uniform float u_ball_radius;
uniform vec3 u_ball_rgb;
out vec3 v_nrm;
out vec3 v_color;
void main() {
    vec3 world;
    vec3 n;
    v_color = i_color;
    if (u_sphere == 2 && a_ball > 0.5) {
        world = i_b + a_pos * u_ball_radius;
        n = a_nrm;
        v_color = u_ball_rgb;
    } else if (u_sphere != 1) {
        vec3 d = i_b - i_a;
        float len = length(d);
        vec3 z = len > 1e-6 ? d / len : vec3(0.0, 1.0, 0.0);
        vec3 t = abs(z.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
        vec3 x = normalize(cross(t, z));
        vec3 y = cross(z, x);
        world = i_a + (x * a_pos.x + y * a_pos.y) * u_radius + z * a_pos.z * len;
        n = x * a_nrm.x + y * a_nrm.y;
    } else {
        world = i_a + a_pos * u_radius;
        n = a_nrm;
    }
    v_nrm = n;
    gl_Position = u_vp * vec4(world, 1.0);
}
"""

_MESH_FS = """
#version 330 core
in vec3 v_nrm;
in vec3 v_color;
uniform vec3 u_light;
uniform vec3 u_fill;
out vec4 frag;
void main() {
    vec3 n = normalize(v_nrm);
    float shade = 0.32 + 0.62 * max(dot(n, u_light), 0.0) + 0.22 * max(dot(n, u_fill), 0.0);
    frag = vec4(v_color * shade, 1.0);
}
"""

_LINE_VS = """
#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_color;
uniform mat4 u_vp;
out vec4 v_color;
void main() {
    v_color = a_color;
    gl_Position = u_vp * vec4(a_pos, 1.0);
}
"""

_LINE_FS = """
#version 330 core
in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; }
"""


class RenderError(RuntimeError):
    """A shader or framebuffer could not be made (one line for the banner)."""


def _compile(vs: str, fs: str) -> int:
    prog = GL.glCreateProgram()
    shaders = []
    for kind, src in ((GL.GL_VERTEX_SHADER, vs), (GL.GL_FRAGMENT_SHADER, fs)):
        sh = GL.glCreateShader(kind)
        GL.glShaderSource(sh, src)
        GL.glCompileShader(sh)
        if not GL.glGetShaderiv(sh, GL.GL_COMPILE_STATUS):
            raise RenderError(f"shader compile failed: {GL.glGetShaderInfoLog(sh)!r}")
        GL.glAttachShader(prog, sh)
        shaders.append(sh)
    GL.glLinkProgram(prog)
    if not GL.glGetProgramiv(prog, GL.GL_LINK_STATUS):
        raise RenderError(f"shader link failed: {GL.glGetProgramInfoLog(prog)!r}")
    for sh in shaders:
        GL.glDeleteShader(sh)
    return int(prog)


def _cylinder(segments: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Unit cylinder along +Z (z in 0..1, radius 1) as triangles, counter-clockwise seen
    from outside: positions, normals."""
    a = 2 * np.pi * np.arange(segments) / segments
    b = np.roll(a, -1)
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    z0, z1 = np.zeros(segments), np.ones(segments)
    # Two triangles per side quad: (a0, b0, b1), (a0, b1, a1).
    pos = np.stack([
        np.stack([ca, sa, z0], -1), np.stack([cb, sb, z0], -1), np.stack([cb, sb, z1], -1),
        np.stack([ca, sa, z0], -1), np.stack([cb, sb, z1], -1), np.stack([ca, sa, z1], -1),
    ], 1).reshape(-1, 3)
    nrm = pos.copy()
    nrm[:, 2] = 0.0
    return pos.astype(np.float32), nrm.astype(np.float32)


def _sphere(rings: int = 8, segments: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Unit sphere as triangles, counter-clockwise seen from outside (positions = normals)."""
    th = np.linspace(0, np.pi, rings + 1)
    ph = np.linspace(0, 2 * np.pi, segments + 1)
    t0, t1 = th[:-1, None], th[1:, None]
    p0, p1 = ph[None, :-1], ph[None, 1:]

    def pt(t, p):
        return np.stack(np.broadcast_arrays(np.sin(t) * np.cos(p), np.cos(t),
                                            np.sin(t) * np.sin(p)), -1)

    quads = [pt(t0, p0), pt(t1, p1), pt(t1, p0), pt(t0, p0), pt(t0, p1), pt(t1, p1)]
    pos = np.stack(quads, 2).reshape(-1, 3).astype(np.float32)
    return pos, pos.copy()


def _indexed(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangle-list vertices (n, k) as unique vertices (m, k) float32 and an index list
    (3 t,) uint16 of the t <= n / 3 triangles that cover pixels: shared corners are
    shaded once (software GL shades every vertex it is given, six times a quad's corner
    without indices), and a triangle with two corners the same (at a sphere's poles) is
    left out (software GL sets up every triangle it is given, in every frame)."""
    unique, first, index = np.unique(np.round(vertices, 6), axis=0, return_index=True,
                                     return_inverse=True)
    corners = index.reshape(-1, 3)
    covers = ((corners[:, 0] != corners[:, 1]) & (corners[:, 1] != corners[:, 2])
              & (corners[:, 2] != corners[:, 0]))
    return (np.ascontiguousarray(vertices[first], np.float32),
            np.ascontiguousarray(corners[covers].reshape(-1), np.uint16))


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = np.array([0.0, 1.0, 0.0])
            ) -> np.ndarray:
    """World-to-camera matrix (4, 4), camera looking from ``eye`` at ``target``."""
    f = np.asarray(target, float) - np.asarray(eye, float)
    f /= max(np.linalg.norm(f), 1e-9)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-6:  # looking straight up/down
        s = np.cross(f, np.array([0.0, 0.0, 1.0]))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ np.asarray(eye, float)
    return m


def translation(offset: np.ndarray) -> np.ndarray:
    """The matrix (4, 4) moving points by ``offset`` (3,)."""
    m = np.eye(4)
    m[:3, 3] = offset
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / np.tan(np.radians(fov_y_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(half_w: float, half_h: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0], m[1, 1] = 1.0 / half_w, 1.0 / half_h
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def _color_texture(width: int, height: int) -> tuple[int, int]:
    """An RGBA texture and a framebuffer drawing into it."""
    tex = int(GL.glGenTextures(1))
    GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
    GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, GL.GL_RGBA8, width, height, 0,
                    GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, None)
    for name, value in ((GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR),
                        (GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR),
                        (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE),
                        (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)):
        GL.glTexParameteri(GL.GL_TEXTURE_2D, name, value)
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    fbo = int(GL.glGenFramebuffers(1))
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
    GL.glFramebufferTexture2D(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_TEXTURE_2D, tex, 0)
    GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
    return tex, fbo


class RenderTarget:
    """A multisampled framebuffer resolved into a plain RGBA texture of the same size; with
    ``samples=0`` the texture is drawn into directly (with a depth buffer), no resolve."""

    def __init__(self, width: int, height: int, samples: int = 4) -> None:
        self.width, self.height = max(1, int(width)), max(1, int(height))
        self.samples = int(samples)
        self.texture, self.resolve_fbo = _color_texture(self.width, self.height)
        self.direct = self.samples == 0
        # Direct: the texture's own framebuffer gets the depth buffer (on software GL the
        # copy of a resolve costs as much as drawing the skeleton).
        self.fbo = self.resolve_fbo if self.direct else int(GL.glGenFramebuffers(1))
        self.color_rb, self.depth_rb = (int(x) for x in GL.glGenRenderbuffers(2))
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        attachments = ((self.color_rb, GL.GL_RGBA8, GL.GL_COLOR_ATTACHMENT0),
                       (self.depth_rb, GL.GL_DEPTH_COMPONENT24, GL.GL_DEPTH_ATTACHMENT))
        for rb, fmt, att in attachments[1:] if self.direct else attachments:
            GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, self.samples, fmt,
                                                self.width, self.height)
            GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, att, GL.GL_RENDERBUFFER, rb)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, 0)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            self.delete()
            raise RenderError(f"offscreen framebuffer incomplete (status 0x{int(status):x})")

    def begin(self, clear_rgb: tuple[float, float, float]) -> tuple:
        """Bind for drawing; returns the state to hand to :meth:`end`."""
        prev_fbo = GL.glGetIntegerv(GL.GL_FRAMEBUFFER_BINDING)
        prev_vp = GL.glGetIntegerv(GL.GL_VIEWPORT)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self.fbo)
        GL.glViewport(0, 0, self.width, self.height)
        GL.glClearColor(*clear_rgb, 1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        # Bones and joints are closed (a bone's open ends are inside the joints' balls):
        # the faces turned away are never seen. On software GL, setting up those hidden
        # halves of every triangle cost more than the rest of the 3D view's frame.
        GL.glEnable(GL.GL_CULL_FACE)
        GL.glCullFace(GL.GL_BACK)
        GL.glDisable(GL.GL_SCISSOR_TEST)
        GL.glDisable(GL.GL_BLEND)
        return int(prev_fbo), [int(v) for v in prev_vp]

    def end(self, saved: tuple, resolve_into: int | None = None) -> None:
        """Resolve into the texture (or the framebuffer ``resolve_into``) and restore the
        previous framebuffer and viewport."""
        prev_fbo, vp = saved
        if not (self.direct and resolve_into is None):
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self.fbo)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER,
                                 self.resolve_fbo if resolve_into is None else resolve_into)
            GL.glBlitFramebuffer(0, 0, self.width, self.height, 0, 0, self.width, self.height,
                                 GL.GL_COLOR_BUFFER_BIT, GL.GL_NEAREST)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, prev_fbo)
        GL.glViewport(*vp)
        GL.glDisable(GL.GL_DEPTH_TEST)
        GL.glDisable(GL.GL_CULL_FACE)

    def delete(self) -> None:
        GL.glDeleteFramebuffers(1 if self.direct else 2, list({self.fbo, self.resolve_fbo}))
        GL.glDeleteRenderbuffers(2, [self.color_rb, self.depth_rb])
        GL.glDeleteTextures([self.texture])


class SkeletonRenderer:
    """Shaders, meshes and the draw calls for skeletons and the ground grid."""

    def __init__(self) -> None:
        self.mesh_prog = _compile(_MESH_VS, _MESH_FS)
        self.line_prog = _compile(_LINE_VS, _LINE_FS)
        self._u = {name: GL.glGetUniformLocation(self.mesh_prog, name)
                   for name in ("u_vp", "u_radius", "u_sphere", "u_light", "u_fill",
                                "u_ball_radius", "u_ball_rgb")}
        self._u_line_vp = GL.glGetUniformLocation(self.line_prog, "u_vp")
        self._meshes = {}
        # Few facets: joints are a few pixels across, and on software GL every triangle of
        # every frame is set up on the GUI thread.
        cylinder, sphere = _cylinder(8), _sphere(4, 6)
        # A bone and the joint at its end in one mesh: a whole skeleton in one draw call.
        flags = np.concatenate([np.zeros(len(cylinder[0])), np.ones(len(sphere[0]))])[:, None]
        bone_ball = (np.concatenate([cylinder[0], sphere[0]]), np.concatenate([cylinder[1], sphere[1]]))
        for name, (pos, nrm), ball in (("cylinder", cylinder, None), ("sphere", sphere, None),
                                       ("bone_ball", bone_ball, flags)):
            vao = int(GL.glGenVertexArrays(1))
            vbo, ibo, ebo = (int(x) for x in GL.glGenBuffers(3))
            GL.glBindVertexArray(vao)
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vbo)
            columns = [pos, nrm] if ball is None else [pos, nrm, ball]
            data, index = _indexed(np.concatenate(columns, 1))
            stride = data.shape[1] * 4
            GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, ebo)  # kept by the VAO
            GL.glBufferData(GL.GL_ELEMENT_ARRAY_BUFFER, index.nbytes, index, GL.GL_STATIC_DRAW)
            for loc, off in ((0, 0), (1, 12)):
                GL.glEnableVertexAttribArray(loc)
                GL.glVertexAttribPointer(loc, 3, GL.GL_FLOAT, False, stride, ctypes.c_void_p(off))
            if ball is not None:
                GL.glEnableVertexAttribArray(5)
                GL.glVertexAttribPointer(5, 1, GL.GL_FLOAT, False, stride, ctypes.c_void_p(24))
            GL.glBindBuffer(GL.GL_ARRAY_BUFFER, ibo)
            for loc, off in ((2, 0), (3, 12), (4, 24)):  # per instance: a, b, colour
                GL.glEnableVertexAttribArray(loc)
                GL.glVertexAttribPointer(loc, 3, GL.GL_FLOAT, False, 36, ctypes.c_void_p(off))
                GL.glVertexAttribDivisor(loc, 1)
            GL.glBindVertexArray(0)
            GL.glBindBuffer(GL.GL_ELEMENT_ARRAY_BUFFER, 0)
            self._meshes[name] = (vao, ibo, len(index))
        self.line_vao = int(GL.glGenVertexArrays(1))
        self.line_vbo = int(GL.glGenBuffers(1))
        self._lines_uploaded: np.ndarray | None = None  # what line_vbo holds
        GL.glBindVertexArray(self.line_vao)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.line_vbo)
        GL.glEnableVertexAttribArray(0)
        GL.glVertexAttribPointer(0, 3, GL.GL_FLOAT, False, 28, ctypes.c_void_p(0))
        GL.glEnableVertexAttribArray(1)
        GL.glVertexAttribPointer(1, 4, GL.GL_FLOAT, False, 28, ctypes.c_void_p(12))
        GL.glBindVertexArray(0)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def _mesh_uniforms(self, vp: np.ndarray, eye_dir: np.ndarray) -> None:
        GL.glUseProgram(self.mesh_prog)
        GL.glUniformMatrix4fv(self._u["u_vp"], 1, GL.GL_TRUE, vp.astype(np.float32))
        key = np.asarray(eye_dir, float) + np.array([0.3, 0.8, 0.2])
        key /= np.linalg.norm(key)
        GL.glUniform3f(self._u["u_light"], *key)
        GL.glUniform3f(self._u["u_fill"], *(-key * np.array([1.0, 0.2, 1.0])))

    def _instances(self, mesh: str, rows: np.ndarray, radius: float, sphere: bool) -> None:
        vao, ibo, n_indices = self._meshes[mesh]
        rows = np.ascontiguousarray(rows, np.float32)
        GL.glUniform1f(self._u["u_radius"], float(radius))
        GL.glUniform1i(self._u["u_sphere"], 2 if mesh == "bone_ball" else 1 if sphere else 0)
        GL.glBindVertexArray(vao)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, ibo)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, rows.nbytes, rows, GL.GL_STREAM_DRAW)
        GL.glDrawElementsInstanced(GL.GL_TRIANGLES, n_indices, GL.GL_UNSIGNED_SHORT, None,
                                   len(rows))
        GL.glBindVertexArray(0)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)

    def draw_skeleton(self, vp: np.ndarray, eye_dir: np.ndarray, segments: np.ndarray,
                      colors: np.ndarray, radius: float, joints: np.ndarray | None = None,
                      joint_radius: float | None = None,
                      joint_rgb: tuple[float, float, float] = (0.84, 0.84, 0.82),
                      joints_at_ends: bool = False) -> None:
        """Draw bones (B, 2, 3) as lit cylinders (colours (B, 3)) and optional joints (N, 3)
        as spheres of ``joint_rgb``, one instanced draw call each; ``joints_at_ends``: a
        joint at every bone's end instead (``joints`` ignored), bones and joints in one
        call."""
        segments = np.asarray(segments, np.float32).reshape(-1, 2, 3)
        finite = np.isfinite(segments).all(axis=(1, 2))
        if not finite.any():
            return
        self._mesh_uniforms(vp, eye_dir)
        rows = np.concatenate([segments[finite, 0], segments[finite, 1],
                               np.asarray(colors, np.float32)[finite]], 1)
        if joints_at_ends:
            GL.glUniform1f(self._u["u_ball_radius"], float(joint_radius or radius * 1.4))
            GL.glUniform3f(self._u["u_ball_rgb"], *joint_rgb)
            self._instances("bone_ball", rows, radius, sphere=False)
            GL.glUseProgram(0)
            return
        self._instances("cylinder", rows, radius, sphere=False)
        if joints is not None:
            joints = np.asarray(joints, np.float32).reshape(-1, 3)
            joints = joints[np.isfinite(joints).all(1)]
            jrows = np.concatenate([joints, joints, np.broadcast_to(
                np.array(joint_rgb, np.float32), joints.shape)], 1)
            self._instances("sphere", jrows, joint_radius or radius * 1.4, sphere=True)
        GL.glUseProgram(0)

    def draw_lines(self, vp: np.ndarray, vertices: np.ndarray) -> None:
        """Draw GL_LINES from (N, 7) rows of x, y, z, r, g, b, a (blended). The same array
        as last time (the ground grid, frame after frame) is not uploaded again."""
        GL.glUseProgram(self.line_prog)
        GL.glUniformMatrix4fv(self._u_line_vp, 1, GL.GL_TRUE, vp.astype(np.float32))
        GL.glEnable(GL.GL_BLEND)
        GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
        GL.glBindVertexArray(self.line_vao)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.line_vbo)
        if vertices is not self._lines_uploaded:
            self._lines_uploaded = vertices
            data = np.ascontiguousarray(vertices, np.float32)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, data.nbytes, data, GL.GL_STATIC_DRAW)
        GL.glDrawArrays(GL.GL_LINES, 0, len(vertices))
        GL.glBindVertexArray(0)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glDisable(GL.GL_BLEND)
        GL.glUseProgram(0)


def ground_grid(center_xz: tuple[float, float], half: float = 5.0, step: float = 0.5
                ) -> np.ndarray:
    """Line vertices (N, 7) of a ground grid on y = 0 around a point, snapped to the step
    so it does not swim as the camera follows the root; fades towards the edge."""
    cx = np.round(center_xz[0] / step) * step
    cz = np.round(center_xz[1] / step) * step
    ticks = np.arange(-half, half + step / 2, step)
    n = len(ticks)
    major = np.isclose(np.mod(np.round(ticks / step), 2), 0)
    alpha = np.where(major, 0.55, 0.3)
    xs = np.empty((n, 2, 7), np.float32)  # lines along z at each x
    xs[:, 0, :3] = np.stack([cx + ticks, np.zeros(n), np.full(n, cz - half)], 1)
    xs[:, 1, :3] = np.stack([cx + ticks, np.zeros(n), np.full(n, cz + half)], 1)
    zs = np.empty((n, 2, 7), np.float32)  # lines along x at each z
    zs[:, 0, :3] = np.stack([np.full(n, cx - half), np.zeros(n), cz + ticks], 1)
    zs[:, 1, :3] = np.stack([np.full(n, cx + half), np.zeros(n), cz + ticks], 1)
    for arr in (xs, zs):
        arr[:, :, 3:6] = (0.55, 0.58, 0.62)
        arr[:, :, 6] = alpha[:, None] * (1 - np.abs(ticks) / (half + step))[:, None]
    return np.concatenate([xs, zs]).reshape(-1, 7)


class ThumbnailCache:
    """Skeletons rendered once each into a texture, the most recently used kept.

    Parameters
    ----------
    renderer : SkeletonRenderer
    size : int
        Texture edge in pixels.
    background : (r, g, b)
    capacity : int
        Textures kept (older ones are deleted).
    samples : int
        MSAA samples.
    """

    def __init__(self, renderer: SkeletonRenderer, size: int, background: tuple[float, float, float],
                 capacity: int = 96, samples: int = 4) -> None:
        self.renderer = renderer
        self.size = int(size)
        self.background = tuple(background)
        self.capacity = int(capacity)
        self.samples = samples
        # One multisampled scratch target; each thumbnail keeps only a resolved texture.
        self._scratch: RenderTarget | None = None
        self._targets: OrderedDict[Hashable, tuple[int, int]] = OrderedDict()
        self.rendered = 0  # renders so far (tests / benchmark: never per frame)

    def texture(self, key: Hashable, segments: np.ndarray, colors: np.ndarray,
                joints: np.ndarray, direction: np.ndarray) -> int:
        """The texture of bones ``segments`` (B, 2, 3) coloured ``colors`` (B, 3) with
        ``joints`` (N, 3), seen from ``direction`` (3,); rendered on first use of ``key``."""
        found = self._targets.get(key)
        if found is not None:
            self._targets.move_to_end(key)
            return found[0]
        if self._scratch is None:
            self._scratch = RenderTarget(self.size, self.size, self.samples)
        tex, fbo = _color_texture(self.size, self.size)
        self._render(self._scratch, np.asarray(segments, float), colors, np.asarray(joints, float),
                     np.asarray(direction, float), fbo)
        self._targets[key] = (tex, fbo)
        while len(self._targets) > self.capacity:
            _, (old_tex, old_fbo) = self._targets.popitem(last=False)
            GL.glDeleteFramebuffers(1, [old_fbo])
            GL.glDeleteTextures([old_tex])
        self.rendered += 1
        return tex

    def warm_up(self) -> None:
        """Render one throwaway thumbnail (a single bone): the driver compiles its shader
        variants now, not when the first real posture is waiting for its candidates."""
        bone = np.array([[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])
        self.texture("__warm_up__", bone, np.ones((1, 3)), bone[0], np.array([0.0, 0.0, 1.0]))
        tex, fbo = self._targets.pop("__warm_up__")
        GL.glDeleteFramebuffers(1, [fbo])
        GL.glDeleteTextures([tex])
        self.rendered -= 1

    def has(self, key: Hashable) -> bool:
        return key in self._targets

    def get(self, key: Hashable) -> int | None:
        """The texture of ``key`` if it was rendered (and now the most recently used)."""
        found = self._targets.get(key)
        if found is None:
            return None
        self._targets.move_to_end(key)
        return found[0]

    def _render(self, target: RenderTarget, segments: np.ndarray, colors: np.ndarray,
                joints: np.ndarray, d: np.ndarray, into_fbo: int) -> None:
        ok = joints[np.isfinite(joints).all(1)]
        center = (ok.min(0) + ok.max(0)) / 2 if len(ok) else np.zeros(3)
        right = np.cross([0.0, 1.0, 0.0], d)
        proj2 = np.stack([(ok - center) @ right, (ok - center)[:, 1]], 1) if len(ok) else np.ones((1, 2))
        # A margin around the figure so the joint spheres are not cut at the edge.
        half = max(float(np.abs(proj2).max()) * 1.18, 0.3)
        vp = orthographic(half, half, 0.1, 20.0) @ look_at(center + d * 8.0, center)
        saved = target.begin(self.background)
        try:
            self.renderer.draw_skeleton(vp, d, segments, colors, radius=half * 0.045,
                                        joints=joints, joint_radius=half * 0.06)
        finally:
            target.end(saved, resolve_into=into_fbo)
