// Saving a file from the page: a Blob handed to the browser through a temporary <a download>
// (the study JSON, evaluation and channel CSVs, plot PNGs).

/** Saves `blob` as `name` through an <a download>. */
export function downloadBlob(name: string, blob: Blob): void {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
