"""The export methods of :class:`~control_shapers.Shaper` (private).

:meth:`to_json`, :meth:`from_json` and :meth:`to_c` write and read the
formats of :mod:`control_shapers.deploy`; :class:`_ExportMixin` gives them
to the shaper class (which provides ``_plain``, ``_amplitudes``,
``_times``, ``_name`` and ``_zeros_at``).
"""

from .deploy import _from_json, _to_c, _to_json

__all__ = []


class _ExportMixin:
    """Shaper export: JSON documents and C headers."""

    def to_json(self, *, indent=None):
        """The shaper as a JSON document that :meth:`from_json` reads back.

        Parameters
        ----------
        indent : int, optional
            Indentation of the document (as in :func:`json.dumps`);
            default one line.

        Returns
        -------
        str
            A JSON object with ``format`` (``"control_shapers.Shaper"``),
            ``version`` (1), ``name`` (string or null), ``amplitudes``,
            ``times`` (seconds) and ``design_poles`` (``[real, imag]``
            pairs, rad/s; see :attr:`design_poles`).  Numbers are printed
            with the shortest decimal that reads back to the same double,
            so the round trip is exact.

        Notes
        -----
        The document stores the impulse sequence, not the family: a
        :class:`ZV`, :class:`EI` or any other subclass reads back as a
        plain :class:`Shaper` with the same name, amplitudes, times and
        design poles (so :meth:`digitize` splits it the same way).

        Examples
        --------
        >>> import control_shapers as cs
        >>> zv = cs.ZV(1.0)
        >>> back = cs.Shaper.from_json(zv.to_json())
        >>> type(back).__name__, back.name == zv.name
        ('Shaper', True)
        >>> bool((back.times == zv.times).all())
        True
        """
        return _to_json(self._amplitudes, self._times, self._name,
                        self._zeros_at, indent=indent)

    @classmethod
    def from_json(cls, text):
        """Read a shaper written by :meth:`to_json`.

        Parameters
        ----------
        text : str
            The JSON document.

        Returns
        -------
        Shaper
            A plain :class:`Shaper` (whatever class it is called on) with
            the document's name, amplitudes, times and design poles,
            bit-identical to the shaper that wrote it.

        Raises
        ------
        ValueError
            If `text` is not JSON, a key is missing, unknown or of the
            wrong type, the ``format`` or ``version`` is not this
            release's, or the impulses are not valid (see
            :class:`Shaper`).
        TypeError
            If `text` is not a string.

        Examples
        --------
        >>> import control_shapers as cs
        >>> text = cs.Shaper([0.5, 0.5], [0.0, 1.0], name='ZV').to_json()
        >>> cs.Shaper.from_json(text)
        Shaper([0.5, 0.5], [0., 1.], name='ZV')
        """
        amplitudes, times, name, poles = _from_json(text)
        return cls._plain(amplitudes, times, name, poles)

    def to_c(self, dt, name="shaper"):
        """A self-contained C99 header running the shaper at sample time `dt`.

        The header defines ``NAME_state`` (a ring buffer of the last
        ``max delay + 1`` inputs), ``void NAME_init(NAME_state *)`` and
        ``double NAME_step(NAME_state *, double u)``, which returns
        ``y[k] = sum_j c[j] u[k - d[j]]``; the coefficients are printed
        with ``%.17g`` (exact doubles) and the delays ``d[j] = T_j / dt``
        as integers.  It builds with ``gcc -std=c99 -Wall -Werror
        -pedantic`` and sums the taps in the order of
        :class:`~control_shapers.deploy.StreamingShaper`, whose output it
        reproduces (bit for bit without floating-point contraction).

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0); every impulse time must be a
            multiple of it (use :meth:`digitize` first).
        name : str, optional
            C identifier prefixed to every name in the header; the macros
            use it in upper case (``SHAPER_NTAPS``, ``SHAPER_BUFFER_SIZE``,
            ``SHAPER_DT``, guard ``CONTROL_SHAPERS_SHAPER_H``).

        Returns
        -------
        str
            The header's text.

        Raises
        ------
        ValueError
            If `dt` is not > 0, an impulse time is off the grid, or
            `name` is not a valid C identifier.

        Examples
        --------
        >>> import control_shapers as cs
        >>> header = cs.ZV.from_hz(45.0).digitize(1e-3).to_c(1e-3, name="zv")
        >>> print(header[header.index("#define ZV_NTAPS"):].splitlines()[0])
        #define ZV_NTAPS 3
        """
        return _to_c(self._amplitudes, self._times, dt, name,
                     title=self._name)
