"""The GUI's heavy work on the tab's own worker thread: one job after another, each with its
fraction done on the progress bar, queued work said, and a Cancel that stops a job at its next
block; its result comes back to the page on the document's next tick."""

from __future__ import annotations

import logging

from sim.gui.session import GuiError

logger = logging.getLogger(__name__)


class _Work:
    """Jobs off the page's thread (``_background``), their progress and Cancel."""

    def _background(self, label: str, work, then, *, quiet: bool = False) -> None:
        """``then(work(progress))``, with ``work`` on the tab's worker thread (requests queue in order).
        ``work(progress)`` reports ``progress(done, total, what)``: the bar shows the fraction done.
        The status line says what is being done and, at the end, "done" or "stopped" (a
        ``quiet`` job, prepared ahead for the user, shows only the bar)."""
        self.progress.visible, self.progress.active, self.progress.value = True, True, -1
        self.cancel.visible = True
        job = (label, quiet)
        self._pending.append(job)
        if not quiet:  # said at once: under way, or queued behind the work under way
            ahead = [j[0] for j in self._pending[:-1] if not j[1]]
            self.status.object = f"queued: {label} (after {ahead[0]})" if ahead else f"working: {label} ..."
        generation = self._generation

        def fraction(done: int, total: int, what: str) -> None:  # from the worker: the page updates on its tick
            if generation != self._generation:  # Cancel was pressed since this job was asked for
                raise GuiError(f"cancelled: {label}")
            value = int(100 * done / max(1, total))
            text = None if quiet else f"working: {what}, {done} of {total}"
            self.doc.add_next_tick_callback(lambda: self._progress(value, text))

        def work_unless_cancelled(progress):
            progress(0, 1, label)  # a job queued behind a cancelled one is cancelled too
            return work(progress)

        def done(future):
            def back():
                self._pending.remove(job)
                if not self._pending:
                    self.progress.visible, self.progress.active = False, False
                    self.cancel.visible = False
                try:
                    result = future.result()
                except (GuiError, ValueError) as exc:
                    if not quiet:
                        self.status.object = f"stopped: {label}"
                    self._say(str(exc))
                    return
                except Exception as exc:  # shown, and logged with its traceback for the developer
                    logger.exception("scenefam gui: %s failed", label)
                    if not quiet:
                        self.status.object = f"stopped: {label}"
                    self._say(f"{label} failed: {exc}")
                    return
                if then is not None and self._guard(then, result) and not quiet:
                    self._say(None)  # what went wrong before is put right
                if not quiet and str(self.status.object).startswith("working:"):
                    after = [j[0] for j in self._pending if not j[1]]  # what is queued runs next: said so
                    self.status.object = f"working: {after[0]} ..." if after else f"done: {label}"

            self.doc.add_next_tick_callback(back)

        self.executor.submit(work_unless_cancelled, fraction).add_done_callback(done)

    def _cancel_work(self) -> None:
        """Stop the work under way and what is queued behind it, at their next block."""
        self._generation += 1

    def _progress(self, value: int, text: str | None) -> None:
        if self._pending:
            self.progress.active, self.progress.value = False, value
            if text is not None:
                queued = [j[0] for j in self._pending[1:] if not j[1]]
                self.status.object = text + (f" (then: {'; '.join(queued)})" if queued else "")

    def _prepared(self, then) -> None:
        settings = self.settings()
        self.session.route()  # refuse a short or broken route before any work
        self._background(
            f"views at {settings.resolution}x{settings.resolution} and the per-node table",
            lambda progress: self.session.setup(settings, progress=progress),
            then,
        )
