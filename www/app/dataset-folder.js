// A folder given to the page — chosen with the folder picker (<input webkitdirectory>) or dropped
// on the Camera panel (DataTransferItem.webkitGetAsEntry) — read as `monoslam track DIR` reads
// one: a TUM RGB-D or EuRoC ASL dataset (the wasm `datasetPlan` says which files to read, and
// `datasetFromTexts` parses them: the images in time order, their frame ids, the camera's config,
// the truth associated by time; errors name the file and the line), else a plain folder of PNG
// and JPEG images (its own files, in the order of their names). Nothing is parsed here.

import { readText } from '../views/files.js';

/** A folder with more files than this is refused (a dataset has thousands). */
export const MAX_FOLDER_FILES = 200_000;
/** The image files a plain folder's images are taken from (as `monoslam track DIR`). */
const IMAGE_EXTENSIONS = /\.(png|jpe?g)$/i;

/** A folder: `name`, and `files`, a Map from each file's path (`name/rgb/1.png`: `/`-separated,
 * as webkitRelativePath) to a function giving its File. */
function folder(name, files) {
  if (files.size > MAX_FOLDER_FILES) {
    throw new Error(`${name}: ${files.size.toLocaleString('en')} files, more than the ${MAX_FOLDER_FILES.toLocaleString('en')} this page reads from a folder (monoslam track DIR reads any number)`);
  }
  return { name, files };
}

/** The folder of an <input webkitdirectory>'s FileList. */
export function folderFromInput(list) {
  const files = new Map();
  for (const f of list) files.set(f.webkitRelativePath || f.name, () => Promise.resolve(f));
  const first = [...files.keys()][0] ?? '';
  return folder(first.split('/')[0] || 'folder', files);
}

/** What was dropped (a DataTransfer): `{folder}` for a folder (read through the entries API),
 * else `{files}` (File objects); an Error for several folders. */
export async function dropped(transfer) {
  const entries = [...transfer.items].map((item) => item.webkitGetAsEntry?.()).filter(Boolean);
  const dirs = entries.filter((e) => e.isDirectory);
  if (dirs.length > 1) throw new Error(`${dirs.length} folders were dropped: drop one folder (a dataset, or a folder of images) at a time`);
  if (dirs.length === 1) return { folder: await folderFromEntry(dirs[0]) };
  return { files: [...transfer.files] };
}

/** A dropped folder's files, by path (`name/…`), read through its DirectoryReader. */
async function folderFromEntry(dir) {
  const files = new Map();
  const pending = [dir];
  while (pending.length) {
    const d = pending.pop();
    const reader = d.createReader();
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (!batch.length) break;
      for (const e of batch) {
        if (e.isDirectory) pending.push(e);
        else files.set(e.fullPath.replace(/^\//, ''), () => new Promise((resolve, reject) => e.file(resolve, reject)));
      }
      if (files.size > MAX_FOLDER_FILES) return folder(dir.name, files);
    }
  }
  return folder(dir.name, files);
}

/** The kinds of text file a dataset has, as files.js's size limits name them. */
const KINDS = { list: 'image list', calibration: 'config', truth: 'truth', truthSensor: 'config', camera: 'config' };

/**
 * Reads `f` (a folder) with the wasm `wasm`: `{kind: 'dataset', dataset, plan}` (the wasm
 * `datasetFromTexts`'s), or `{kind: 'images', files: [File]}` for a folder of PNG or JPEG images;
 * throws an Error naming the file (and the line) otherwise.
 */
export async function readFolder(wasm, f) {
  const paths = [...f.files.keys()];
  const plan = wasm.datasetPlan(paths);
  if (!plan) {
    const prefix = `${f.name}/`;
    const own = paths.filter((p) => p.startsWith(prefix) && !p.slice(prefix.length).includes('/') && IMAGE_EXTENSIONS.test(p));
    if (!own.length) {
      throw new Error(`${f.name}: not a dataset folder — no rgb.txt (TUM RGB-D) or mav0/cam0/data.csv (EuRoC ASL) — and no PNG or JPEG images in it`);
    }
    return { kind: 'images', files: await Promise.all(own.map((p) => f.files.get(p)())) };
  }
  const texts = {};
  for (const key of Object.keys(KINDS)) {
    const path = plan[key];
    if (path) texts[key] = await readText(await f.files.get(path)(), KINDS[key], path);
  }
  return { kind: 'dataset', plan, dataset: wasm.datasetFromTexts(plan, texts, paths) };
}
