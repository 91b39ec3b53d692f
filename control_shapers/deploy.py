"""A shaper on a controller: the streaming FIR filter.

:class:`StreamingShaper` runs the FIR filter of a shaper whose impulse
times are on the sample grid, sample by sample or block by block.  The
JSON document and the C99 header of a shaper are written by
:meth:`Shaper.to_json <control_shapers.Shaper.to_json>` and
:meth:`Shaper.to_c <control_shapers.Shaper.to_c>`.
"""

import copy

import numpy as np

from . import _validate
from .shapers._export import _impulse_data, _sample_taps
from .shapers.scheduled import ScheduledShaper, _run
from .shapers.smoother import Smoother

__all__ = ["StreamingShaper", "ScheduledStreamingShaper"]


# -- streaming -------------------------------------------------------------
class StreamingShaper:
    r"""Real-time FIR filter of a shaper sampled at `dt`.

    :math:`y[k] = \sum_j c_j u[k - d_j]`, with coefficients ``c_j`` the
    shaper's amplitudes and integer delays ``d_j = T_j / dt``; the input
    before the first sample is taken as zero, as in
    :meth:`Shaper.shape <control_shapers.Shaper.shape>`, which gives the
    same output (a zero-order-hold staircase on the same grid).

    Parameters
    ----------
    shaper : Shaper or Smoother
        The shaper (any object with 1-D ``amplitudes`` and ``times`` in
        seconds), or a :class:`~control_shapers.Smoother`, which runs as
        the exact FIR filter of its :meth:`Smoother.digitize(dt)
        <control_shapers.Smoother.digitize>`.  Every impulse time must be
        a multiple of `dt` (to 1e-9 of a sample); put it on the grid with
        :meth:`Shaper.digitize(dt) <control_shapers.Shaper.digitize>`.
    dt : float
        Sample time in seconds (finite, > 0).

    Attributes
    ----------
    delays : ndarray of int
        Sample delays ``d_j``, increasing.
    coefficients : ndarray
        Tap coefficients ``c_j`` (dimensionless), in the order of `delays`.
    dt : float
        Sample time in seconds.
    buffer_size : int
        Length of the ring buffer of past inputs, ``max(delays) + 1``.

    Raises
    ------
    ValueError
        If `dt` is not finite and > 0, an impulse time is off the grid or
        the longest delay is more than the buffer holds (see Notes).
    TypeError
        If `shaper` has no ``amplitudes`` and ``times``.

    Notes
    -----
    The state is a ring buffer of the last ``max(delays) + 1`` inputs:
    memory is O(taps + max delay), whatever the length of the stream.
    The buffer holds at most 16,777,216 samples (128 MiB; 4.6 hours at
    1 kHz), the same bound as the header of :meth:`Shaper.to_c
    <control_shapers.Shaper.to_c>`: a longer delay raises ``ValueError``
    before anything is allocated.  :func:`copy.copy`,
    :func:`copy.deepcopy` and pickling give an independent filter with
    the same past inputs (the copy's own buffer) and read-only `delays`
    and `coefficients`.
    :meth:`step` costs O(taps); :meth:`process` of ``n`` samples costs
    O(max delay + n taps) and holds one block-sized work array.
    :meth:`step` and :meth:`process` add the taps in the same order
    (increasing delay) with the same floating-point operations, so any
    split of an input into blocks and single steps gives bit-identical
    output.  The C header of :meth:`Shaper.to_c
    <control_shapers.Shaper.to_c>` sums in the same order.

    Examples
    --------
    A 45 Hz ZVD shaper, put on a 1 kHz grid, fed a unit step in blocks:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> from control_shapers.deploy import StreamingShaper
    >>> shaper = cs.ZVD.from_hz(45.0).digitize(1e-3)
    >>> stream = StreamingShaper(shaper, 1e-3)
    >>> stream.delays
    array([ 0, 11, 12, 22, 23])
    >>> y = np.concatenate([stream.process(np.ones(10)),
    ...                     stream.process(np.ones(20))])
    >>> t = np.arange(30) * 1e-3
    >>> bool(np.all(y == shaper.shape(t, 1.0)))
    True
    >>> round(stream.step(1.0), 12)
    1.0
    """

    def __init__(self, shaper, dt):
        self._dt = _validate.positive(dt, "dt")
        shaper = _as_impulses(shaper, self._dt)
        amplitudes, times = _impulse_data(shaper)
        # _sample_taps refuses a buffer longer than the bound of to_c.
        delays, coefficients = _sample_taps(amplitudes, times, self._dt)
        delays.setflags(write=False)
        coefficients.setflags(write=False)
        self._delays = delays
        self._coefficients = coefficients
        # Plain Python copies for step(): the same IEEE operations as the
        # vectorised path, without per-sample array overhead.
        self._taps = list(zip(coefficients.tolist(), delays.tolist()))
        self._ring = np.zeros(int(delays[-1]) + 1)
        self._head = 0

    @property
    def delays(self):
        """Integer sample delays ``d_j`` (read-only array, increasing)."""
        return self._delays.view()

    @property
    def coefficients(self):
        """Tap coefficients ``c_j`` (read-only array, order of `delays`)."""
        return self._coefficients.view()

    @property
    def dt(self):
        """Sample time in seconds."""
        return self._dt

    @property
    def buffer_size(self):
        """Length of the ring buffer, ``max(delays) + 1`` samples."""
        return self._ring.size

    def __copy__(self):
        # The state is the filter's: a copy gets its own ring buffer and
        # runs on from the same past inputs independently.
        out = object.__new__(type(self))
        out.__dict__.update(self.__dict__)
        out._ring = self._ring.copy()
        out._taps = list(self._taps)
        return out

    def __deepcopy__(self, memo):
        out = object.__new__(type(self))
        memo[id(self)] = out
        state = {key: copy.deepcopy(value, memo)
                 for key, value in self.__dict__.items()}
        # deepcopy makes read-only arrays writeable: keep them read-only.
        for key, value in self.__dict__.items():
            if isinstance(value, np.ndarray) and not value.flags.writeable:
                state[key].setflags(write=False)
        out.__dict__.update(state)
        return out

    def __setstate__(self, state):
        # Unpickled arrays come back writeable: the taps are read-only.
        for key in ("_delays", "_coefficients"):
            state[key] = np.array(state[key])
            state[key].setflags(write=False)
        self.__dict__.update(state)

    def __repr__(self):
        return (f"StreamingShaper({self._delays.size} taps, max delay "
                f"{self._ring.size - 1} samples, dt={self._dt!r})")

    def reset(self):
        """Forget the past inputs (the state after construction)."""
        self._ring[:] = 0.0
        self._head = 0

    def step(self, u):
        r"""Filter one input sample.

        Parameters
        ----------
        u : float
            The input at the current sample (finite real number).

        Returns
        -------
        float
            :math:`y[k] = \sum_j c_j u[k - d_j]`.
        """
        u = _validate.real_scalar(u, "u")
        ring = self._ring
        size = ring.size
        head = (self._head + 1) % size
        ring[head] = u
        self._head = head
        acc = 0.0
        for coefficient, delay in self._taps:
            acc += coefficient * float(ring[(head - delay) % size])
        return acc

    def process(self, inputs):
        """Filter a block of input samples (vectorised over the block).

        Parameters
        ----------
        inputs : array_like
            1-D array of finite real input samples, oldest first (may be
            empty).

        Returns
        -------
        ndarray
            The outputs, same length as `inputs`; the state moves on by
            ``len(inputs)`` samples.
        """
        block = _validate.real_array(inputs, "inputs")
        if block.ndim != 1:
            raise ValueError("inputs must be one-dimensional (use step() "
                             f"for one sample), got shape {block.shape}")
        if not np.all(np.isfinite(block)):
            raise ValueError("inputs must be finite")
        n = block.size
        if n == 0:
            return np.zeros(0)
        ring = self._ring
        size = ring.size
        # The last size - 1 inputs, oldest first, then the block:
        # sample k of the block is history[size - 1 + k].
        past = ring[(self._head + 1 + np.arange(1, size)) % size]
        history = np.concatenate([past, block])
        out = np.zeros(n)
        for coefficient, delay in self._taps:
            start = size - 1 - delay
            out += coefficient * history[start:start + n]
        ring[:] = history[-size:]
        self._head = size - 1
        return out


def _as_impulses(shaper, dt):
    """A smoother's exact FIR filter at `dt` (a Shaper on the grid); any
    other object as it is."""
    if isinstance(shaper, Smoother):
        return shaper.digitize(dt)
    return shaper
# -- scheduled streaming ---------------------------------------------------
class ScheduledStreamingShaper:
    """Real-time filter of a scheduled shaper, switching without a bump.

    Takes the command ``u`` and the scheduling variable ``s`` at each
    sample.  Each increment ``u[k] - u[k-1]`` is shaped with the shaper
    of the cell of ``s[k]`` and keeps it until fully delivered, so a
    switch of cell alone never moves the output: a constant command
    stays constant through any switch.

    Parameters
    ----------
    shaper : ScheduledShaper
        The scheduled shaper; every impulse time of every cell must be a
        multiple of `dt` (digitize each cell's shaper first).
    dt : float
        Sample time in seconds (finite, > 0).

    Attributes
    ----------
    shaper : ScheduledShaper
        The scheduled shaper.
    dt : float
        Sample time in seconds.
    buffer_size : int
        Length of each cell's ring of running sums, the longest delay
        plus one.

    Raises
    ------
    TypeError
        If `shaper` is not a ScheduledShaper.
    ValueError
        If `dt` is not finite and > 0 or an impulse time is off the grid.

    Notes
    -----
    The state is, per cell, a ring of the running sum of the increments
    that arrived in that cell; memory is O(cells x longest delay).
    :meth:`step` costs O(cells + taps), :meth:`process` is vectorised
    over the block; both, :meth:`ScheduledShaper.shape
    <control_shapers.ScheduledShaper.shape>` and the C header of
    :meth:`ScheduledShaper.to_c <control_shapers.ScheduledShaper.to_c>`
    add the same terms in the same order and agree bit for bit.

    Examples
    --------
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> from control_shapers.deploy import ScheduledStreamingShaper
    >>> sched = cs.ScheduledShaper([0.0, 1.0, 2.0],
    ...                            [cs.ZV(20.0).digitize(0.01),
    ...                             cs.ZV(10.0).digitize(0.01)])
    >>> stream = ScheduledStreamingShaper(sched, 0.01)
    >>> y = [stream.step(1.0, s) for s in [0.5] * 30 + [1.5] * 30]
    >>> round(y[0], 2), round(y[-1], 12)
    (0.5, 1.0)
    >>> t = np.arange(60) * 0.01
    >>> stream.reset()
    >>> s = np.where(t < 0.3, 0.5, 1.5)
    >>> bool(np.all(stream.process(np.ones(60), s) == sched.shape(t, 1.0, s)))
    True
    """

    def __init__(self, shaper, dt):
        if not isinstance(shaper, ScheduledShaper):
            raise TypeError("shaper must be a ScheduledShaper, got "
                            f"{type(shaper).__name__}")
        self._dt = _validate.positive(dt, "dt")
        self._shaper = shaper
        self._taps = shaper.taps(self._dt)
        self._size = max(int(d[-1]) for d, _ in self._taps) + 1
        # Plain Python copies for step(): the same IEEE operations as the
        # vectorised path, without per-sample array overhead.
        self._step_taps = [list(zip(c.tolist(), d.tolist()))
                           for d, c in self._taps]
        self._interior = shaper.edges[1:-1].tolist()
        self.reset()

    @property
    def shaper(self):
        """The scheduled shaper."""
        return self._shaper

    @property
    def dt(self):
        """Sample time in seconds."""
        return self._dt

    @property
    def buffer_size(self):
        """Length of each cell's ring, the longest delay plus one."""
        return self._size

    def __repr__(self):
        return (f"ScheduledStreamingShaper({len(self._taps)} cells, buffer "
                f"{self._size} samples, dt={self._dt!r})")

    def reset(self):
        """Forget the past inputs (the state after construction)."""
        self._sums = np.zeros((len(self._taps), self._size))
        self._head = 0
        self._previous = 0.0

    def step(self, u, s):
        """Filter one sample.

        Parameters
        ----------
        u : float
            The command at the current sample (finite).
        s : float
            The scheduling variable at the current sample (finite).

        Returns
        -------
        float
            The shaped command.
        """
        u = _validate.real_scalar(u, "u")
        s = _validate.real_scalar(s, "s")
        cell = 0
        for edge in self._interior:
            if s < edge:
                break
            cell += 1
        du = u - self._previous
        self._previous = u
        sums, size = self._sums, self._size
        previous_head = self._head
        head = (previous_head + 1) % size
        self._head = head
        for m in range(len(self._step_taps)):
            sums[m, head] = float(sums[m, previous_head]) + (
                du if m == cell else 0.0)
        acc = 0.0
        for m, taps in enumerate(self._step_taps):
            row = sums[m]
            for coefficient, delay in taps:
                acc += coefficient * float(row[(head - delay) % size])
        return acc

    def process(self, inputs, schedule):
        """Filter a block of samples (vectorised over the block).

        Parameters
        ----------
        inputs : array_like
            1-D array of finite commands, oldest first (may be empty).
        schedule : float or array_like
            The scheduling variable at each sample (a number is constant).

        Returns
        -------
        ndarray
            The outputs, same length as `inputs`.
        """
        block = _validate.real_array(inputs, "inputs", finite=True)
        if block.ndim != 1:
            raise ValueError("inputs must be one-dimensional (use step() "
                             f"for one sample), got shape {block.shape}")
        s = _validate.real_array(schedule, "schedule", finite=True)
        if s.ndim == 0:
            s = np.full(block.size, float(s))
        if s.shape != block.shape:
            raise ValueError(f"schedule must have one value per input "
                             f"({block.size}), got shape {s.shape}")
        if block.size == 0:
            return np.zeros(0)
        out, self._sums, self._previous = _run(
            self._taps, self._size, self._sums, self._head, self._previous,
            block.astype(float), self._shaper.cell(s))
        self._sums = np.ascontiguousarray(self._sums)
        self._head = self._size - 1
        return out
