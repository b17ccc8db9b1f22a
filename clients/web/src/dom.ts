// The page's elements by id: every module looks them up the same way (the markup is the page's own).

export const $ = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
